// demo: the README's first command. Synthesises an experiment with known truth and runs
// the whole pipeline on it — segment, track, tunnels, simulate, analyse, render — then
// writes DIR/demo.burrow and DIR/report.html and opens the desktop app when a display
// exists.

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>

#include "burrow/analysis/tunnel_forces.h"
#include "burrow/dem/pile.h"
#include "burrow/dem/simulate_stage.h"
#include "burrow/error.h"
#include "burrow/io/project_file.h"
#include "burrow/io/scan_slabs.h"
#include "burrow/io/volume_io.h"
#include "burrow/params/parameters_io.h"
#include "burrow/segment/grain_stage.h"
#include "burrow/synth/experiment.h"
#include "burrow/synth/starter_sample.h"
#include "burrow/track/track_stage.h"
#include "burrow/tunnel/statistics.h"
#include "burrow/tunnel/tunnels.h"
#include "commands.h"
#include "demo_report.h"
#include "project_update.h"
#include "size_option.h"
#ifdef BURROW_HAS_SCENE
#include "burrow/io/png.h"
#include "burrow/scene/movie_writer.h"
#include "burrow/scene/movies.h"
#include "burrow/scene/virtual_display.h"
#endif

extern char** environ;

namespace burrow::cli {

namespace {

namespace fs = std::filesystem;

fs::path own_directory() {
  std::error_code ec;
  const auto self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : self.parent_path();
}

bool display_available() {
  const char* x = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  return (x != nullptr && *x != '\0') || (wayland != nullptr && *wayland != '\0');
}

int open_in_app(const fs::path& project) {
  const auto app = own_directory() / "burrow";
  if (!fs::exists(app)) {
    std::cerr << "burrow-cli: the desktop app was not built (" << app.string()
              << " is missing); open " << project.string() << " with it later\n";
    return 0;
  }
  std::string app_text = app.string(), project_text = project.string();
  char* args[] = {app_text.data(), project_text.data(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, app_text.c_str(), nullptr, nullptr, args, environ) != 0) {
    throw Error("cannot start " + app_text);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 2;
}

// The simulation budget per frame when the user gives no parameters. Every frame of both
// presets reaches equilibrium well within it (the demo's longest, frame 4, takes 25,700
// steps: docs/performance.md); it only stops a run, on another seed or grain count, whose
// frame would not. `burrow-cli simulate` on the result has no budget.
constexpr std::int64_t default_step_budget = 50'000;

struct Timer {
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  [[nodiscard]] double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
};

std::string format(const char* pattern, auto... values) {
  std::array<char, 256> text{};
  std::snprintf(text.data(), text.size(), pattern, values...);
  return text.data();
}

struct DemoOptions {
  std::string out, preset = "demo", params, size = "960x540";
  std::uint64_t seed = 1;
  std::int64_t grains = 0, max_steps = -1;
  int threads = 0;
  bool no_gui = false, no_movies = false, no_repose = false, json = false;
};

// The starter preset: spheres deposited in a frustum, written as a project at once (what
// the app opens when a user wants to look around without running anything).
int write_starter(const DemoOptions& o, const Parameters& parameters, const fs::path& dir,
                  const GlobalOptions& global) {
  TerminalProgress sink(global.verbosity(), CancelToken{});
  Progress progress = sink.progress();
  synth::StarterOptions starter;
  starter.seed = o.seed;
  if (o.grains > 0) {
    starter.grains = o.grains;
  }
  Timer t;
  Project project = synth::make_starter_project(starter, progress.sub_range(0, 0.8));
  project.parameters = parameters;
  const fs::path path = dir / "demo.burrow";
  ProjectUpdate(std::string("demo"), path).save(project, progress.sub_range(0.8, 1.0));
  sink.finish();
  if (o.json) {
    std::cout << nlohmann::json{{"project", path.string()},
                                {"preset", o.preset},
                                {"grains", project.grains.size()},
                                {"seconds", t.seconds()}}
                     .dump(1)
              << "\n";
  } else if (global.verbosity() != Verbosity::quiet) {
    std::cout << "wrote " << path.string() << " (" << project.grains.size() << " grains)\n";
  }
  return !o.no_gui && display_available() ? open_in_app(path) : 0;
}

}  // namespace

Command add_demo_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "demo",
      "synthesise an experiment, run the whole pipeline on it (segment, track, tunnels, "
      "simulate, forces, movies), write DIR/demo.burrow and DIR/report.html, open the app");
  auto o = std::make_shared<DemoOptions>();
  cmd->add_option("--out", o->out, "output directory (created if missing)")->required();
  cmd->add_option("--preset", o->preset,
                  "demo (≈3,000 grains), tiny (≈300 grains, ~2 min) or starter (a generated "
                  "packing only, no pipeline: a project in a second)")
      ->check(CLI::IsMember({"tiny", "demo", "starter"}))
      ->capture_default_str();
  cmd->add_flag("--no-gui", o->no_gui, "do not open the desktop app afterwards");
  cmd->add_flag("--no-movies", o->no_movies, "skip rendering the movies and stills");
  cmd->add_flag("--no-repose", o->no_repose, "skip the angle-of-repose pile (pile.burrow)");
  cmd->add_option("--seed", o->seed, "random seed of the experiment")
      ->check(seed_number)
      ->capture_default_str();
  cmd->add_option("--grains", o->grains, "override the preset's number of grains")
      ->check(CLI::Range(20, 100000));
  cmd->add_option("--max-steps", o->max_steps,
                  "simulation steps per frame at most (default: 50000, more than any frame "
                  "of the presets needs, or the --params file's; 0: no limit)");
  cmd->add_option("--threads", o->threads, "simulation threads (0: every core)")
      ->capture_default_str();
  cmd->add_option("--size", o->size, "movie size WxH")->capture_default_str();
  cmd->add_option("--params", o->params, "TOML file of parameters (see burrow-cli params)");
  cmd->add_flag("--json", o->json, "print the steps and timings as JSON");
  return {
      cmd, [o, &global] {
        const fs::path dir(o->out);
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec) {
          throw FileError("cannot create output directory '" + dir.string() + "': " + ec.message());
        }
        const Parameters parameters = o->params.empty() ? Parameters{} : load_parameters(o->params);
        // The step budget applies to the demo's simulation only: the project keeps the
        // parameters without it, so `burrow-cli simulate` on it runs to equilibrium.
        const std::int64_t budget =
            o->max_steps >= 0 ? o->max_steps : (o->params.empty() ? default_step_budget : 0);
        Parameters simulation_parameters = parameters;
        if (budget > 0) {
          simulation_parameters.dem.max_steps_per_frame = budget;
        }
        const auto [width, height] = parse_size(o->size);
        if (o->preset == "starter") {
          return write_starter(*o, parameters, dir, global);
        }
        // Whether the user has a display, asked before a private one is started for the
        // movies (which sets DISPLAY for this process): the app opens only on the user's.
        const bool user_display = display_available();
#ifdef BURROW_HAS_SCENE
        // What the movies need is checked now, not after the pipeline: the size, the
        // encoder and a display (started here and kept for the run).
        std::unique_ptr<scene::VirtualDisplay> display;
        if (!o->no_movies) {
          scene::RenderOptions sized;
          sized.width = width;
          sized.height = height;
          scene::check_render_options(sized);
          scene::check_movie_encoder(scene::MovieFormat::mp4);
          display = scene::VirtualDisplay::ensure(width, height);
        }
#endif
        // The demo's projects are written at the end, but locked now: a second demo into
        // the same folder is refused at once, not after it has run.
        std::optional<ProjectUpdate> update(std::in_place, "demo", dir / "demo.burrow");
        std::optional<ProjectUpdate> pile_update(std::in_place, "demo", dir / "pile.burrow");
        TerminalProgress sink(global.verbosity(), CancelToken{});
        Progress progress = sink.progress();
        DemoReport report;
        report.preset = o->preset;
        const auto record = [&](std::string name, const Timer& t, std::string detail) {
          report.steps.push_back({std::move(name), t.seconds(), std::move(detail)});
        };

        // 1. The experiment: a high-resolution scan, low-resolution frames, the truth.
        Timer t;
        synth::ExperimentOptions experiment = synth::experiment_preset(o->preset);
        experiment.seed = o->seed;
        if (o->grains > 0) {
          experiment.grains = o->grains;
        }
        const fs::path exp_dir = dir / "experiment";
        const synth::ExperimentSummary made =
            synth::write_experiment(experiment, exp_dir, progress.sub_range(0, 0.08));
        record("synthesise", t,
               format("%zu grains, %zu frames, %zu tunnels, %zu grains dug (truth)", made.grains,
                      made.frame_indices.size(), made.tunnels, made.removed_grains));

        // 2. Segmentation into grains and level-set avatars.
        t = {};
        const fs::path scan_path = exp_dir / "scan-hr.tif";
        Volume scan = io::open_scan(scan_path);
        // The container found in the scan, as a user's scan would need; the truth only
        // tells how far off it is.
        const Container truth_container = synth::read_truth(exp_dir / "truth.h5").container;
        segment::GrainStageResult stage = segment::run_grain_stage(
            scan, parameters, {}, {.build_avatars = true, .detect_container = true},
            progress.sub_range(0.1, 0.35));
        const Container container = stage.container;
        Project project = segment::make_segmented_project(std::move(stage), scan, scan_path,
                                                          parameters, container);
        scan = Volume{};
        project.name = "demo";
        record("segment", t,
               format("%zu grains, %zu avatars; porosity %.3f; container found in the scan: axis "
                      "%.3f mm, floor %.3f mm and bottom radius %.3f mm from the truth",
                      project.grains.size(), project.avatars.size(), project.porosity.bulk,
                      std::hypot(container.axis_center[0] - truth_container.axis_center[0],
                                 container.axis_center[1] - truth_container.axis_center[1]) *
                          1e3,
                      (container.axis_center[2] - truth_container.axis_center[2]) * 1e3,
                      (container.bottom_radius - truth_container.bottom_radius) * 1e3));

        // 3. Which grains the ants removed, frame by frame.
        t = {};
        const track::FrameSeries series = track::find_frames(exp_dir / "frames");
        track::TrackResult tracked =
            track::run_track_stage(project, series, parameters, {}, progress.sub_range(0.35, 0.5));
        const std::size_t removed = tracked.removed;
        track::apply_track_result(project, std::move(tracked), parameters);
        record("track", t,
               format("%zu grains removed over %zu frames", removed,
                      project.excavation.frame_indices.size()));

        // 4. Tunnels: splines, digging angles, radii.
        t = {};
        progress.begin_step("finding tunnels");
        project.tunnels =
            tunnel::detect_tunnels(project.grains, project.excavation, parameters.tunnel);
        project.set_provenance(make_provenance("tunnels", parameters, {"stage:track"}));
        report.statistics = tunnel::tunnel_statistics(project);
        record("tunnels", t, format("%zu tunnels", project.tunnels.size()));

        // 5. The excavation re-run in LS-DEM.
        t = {};
        dem::SimulateOptions simulate;
        simulate.threads = o->threads;
        dem::SimulateResult simulated = dem::run_simulate_stage(
            project, simulation_parameters, simulate, progress.sub_range(0.5, 0.8));
        report.simulated = simulated.report;
        report.kinetic_energy_threshold = simulated.kinetic_energy_threshold;
        report.protocol = simulation_parameters.dem;
        report.relaxation_steps = simulated.relaxation_steps;
        report.relaxed_overlap = simulated.relaxed_overlap;
        report.bonds_created = simulated.bonds_created;
        report.max_steps_per_frame =
            simulation_parameters.dem.max_steps_per_frame < Parameters{}.dem.max_steps_per_frame
                ? simulation_parameters.dem.max_steps_per_frame
                : 0;
        std::size_t converged = 0;
        for (const auto& f : simulated.report) {
          converged += f.converged ? 1 : 0;
        }
        const std::size_t simulated_frames = simulated.report.size();
        const std::int64_t total_steps = simulated.total_steps;
        dem::apply_simulate_result(project, std::move(simulated), simulation_parameters);
        project.parameters.dem.max_steps_per_frame = parameters.dem.max_steps_per_frame;
        record("simulate", t,
               format("%zu frames, %lld steps, %zu at equilibrium", simulated_frames,
                      static_cast<long long>(total_steps), converged));

        // 6. Forces on the tunnel walls against far grains.
        t = {};
        report.forces =
            analysis::tunnel_forces(project, parameters.tunnel.surface_distance_mm * 1e-3, 10e-3);
        record("forces", t, format("%zu frames", report.forces.size()));

        // 7. The angle-of-repose validation: a small pile poured in LS-DEM.
        std::optional<dem::PileResult> pile;
        if (!o->no_repose) {
          t = {};
          dem::PileOptions pile_options;
          pile_options.grains = 150;
          pile_options.nodes = 120;
          pile_options.seed = o->seed;
          pile_options.threads = o->threads;
          pile = dem::run_pile(parameters, pile_options, progress.sub_range(0.8, 0.82));
          pile_update->save(pile->project);
          report.repose = pile->measurement;
          report.repose_converged = pile->converged;
          report.repose_grains = pile_options.grains;
          record(
              "repose", t,
              format("%zu grains, angle of repose %.1f° ± %.1f° over %zu flanks%s",
                     pile_options.grains, pile->measurement.mean_angle_rad * 180 / std::numbers::pi,
                     pile->measurement.std_angle_rad * 180 / std::numbers::pi,
                     pile->measurement.flanks, pile->converged ? "" : " (not at rest)"));
        }

        t = {};
        const fs::path project_path = dir / "demo.burrow";
        update->save(project, progress.sub_range(0.82, 0.83));
        record("save", t, project_path.filename().string());
        report.project = &project;

    // 7. Movies and stills.
#ifdef BURROW_HAS_SCENE
        if (!o->no_movies) {
          t = {};
          fs::create_directories(dir / "movies");
          fs::create_directories(dir / "figures");
          const std::vector<scene::MovieKind> kinds{
              scene::MovieKind::timeline, scene::MovieKind::cross_sections,
              scene::MovieKind::surface, scene::MovieKind::flythrough, scene::MovieKind::orbit};
          const scene::GrainMeshes meshes(project, scene::RenderOptions{}.mesh_cells_per_radius,
                                          progress.sub_range(0.83, 0.85));
          const Progress movies = progress.sub_range(0.85, 1.0);
          for (std::size_t k = 0; k < kinds.size(); ++k) {
            const std::string name(scene::movie_kind_name(kinds[k]));
            DemoMedia media{name, "movies/" + name + ".mp4", "", ""};
            scene::RenderOptions render;
            render.width = width;
            render.height = height;
            render.duration_s = 4;
            const Progress part =
                movies.sub_range(double(k) / kinds.size(), double(k + 1) / kinds.size());
            try {
              const auto still = scene::render_still(project, meshes, kinds[k], render, 0.6);
              io::write_png(dir / "figures" / (name + ".png"), width, height, 3, still);
              media.still = "figures/" + name + ".png";
              scene::MovieWriter writer(dir / media.movie, scene::MovieFormat::mp4, width, height,
                                        render.fps);
              const scene::MovieReport r = scene::render_movie(
                  project, meshes, kinds[k], render,
                  [&writer](std::span<const std::uint8_t> rgb) { writer.add_frame(rgb); }, part);
              writer.finish();
              media.note = format("%zu frames, %.1f frames/s", r.frames, r.frames_per_second);
            } catch (const ParameterError& e) {
              // The data does not allow this movie (no tunnel found, say): say so, go on.
              media.movie.clear();
              media.note = e.what();
            }
            report.media.push_back(std::move(media));
          }
          try {
            if (!pile) {
              throw ParameterError("skipped (--no-repose)");
            }
            DemoMedia media{"repose", "movies/repose.mp4", "figures/repose.png", ""};
            scene::RenderOptions render;
            render.width = width;
            render.height = height;
            render.duration_s = 4;
            const auto still =
                scene::render_still(pile->project, scene::MovieKind::repose, render, 0.3);
            io::write_png(dir / media.still, width, height, 3, still);
            scene::MovieWriter writer(dir / media.movie, scene::MovieFormat::mp4, width, height,
                                      render.fps);
            const scene::MovieReport r = scene::render_movie(
                pile->project, scene::MovieKind::repose, render,
                [&writer](std::span<const std::uint8_t> rgb) { writer.add_frame(rgb); });
            writer.finish();
            media.note =
                format("%zu frames, %.1f frames/s (pile.burrow)", r.frames, r.frames_per_second);
            report.media.push_back(std::move(media));
          } catch (const ParameterError& e) {
            report.media.push_back({"repose", "", "", e.what()});
          }
          record("render", t, format("%zu movies", kinds.size() + 1));
        }
#else
        (void)width;
        (void)height;
#endif
        write_demo_report(report, dir / "report.html");
        sink.finish();

        nlohmann::json steps = nlohmann::json::array();
        double total = 0;
        for (const DemoStep& s : report.steps) {
          steps.push_back({{"step", s.name}, {"seconds", s.seconds}, {"result", s.detail}});
          total += s.seconds;
        }
        if (o->json) {
          nlohmann::json media = nlohmann::json::array();
          for (const DemoMedia& m : report.media) {
            media.push_back(
                {{"kind", m.kind}, {"movie", m.movie}, {"still", m.still}, {"note", m.note}});
          }
          std::cout << nlohmann::json{{"project", project_path.string()},
                                      {"report", (dir / "report.html").string()},
                                      {"preset", o->preset},
                                      {"grains", project.grains.size()},
                                      {"tunnels", project.tunnels.size()},
                                      {"simulation_frames", project.simulation_frames.size()},
                                      {"steps", steps},
                                      {"media", media},
                                      {"seconds", total}}
                           .dump(1)
                    << "\n";
        } else if (global.verbosity() != Verbosity::quiet) {
          std::cout << "wrote " << project_path.string() << " and "
                    << (dir / "report.html").string() << "\n";
          for (const DemoStep& s : report.steps) {
            std::cout << format("  %-11s %7.1f s  ", s.name.c_str(), s.seconds) << s.detail << "\n";
          }
          std::cout << format("  %-11s %7.1f s\n", "total", total);
        }
        // Written: the locks go before the app opens the project, which saves it itself.
        update.reset();
        pile_update.reset();
        if (!o->no_gui && user_display) {
          return open_in_app(project_path);
        }
        return 0;
      }};
}

}  // namespace burrow::cli
