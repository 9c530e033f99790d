// simulate: the excavation re-run in LS-DEM, frame by frame, with checkpoints.

#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "burrow/dem/simulate_stage.h"
#include "burrow/error.h"
#include "burrow/io/project_file.h"
#include "burrow/params/parameters_io.h"
#include "commands.h"
#include "output_guard.h"
#include "project_update.h"

namespace burrow::cli {

namespace {

/// "A:B", "A:" or "A" → first and last frame (last −1: to the end).
std::pair<int, int> parse_frames(const std::string& text) {
  try {
    const auto colon = text.find(':');
    if (colon == std::string::npos) {
      const int f = std::stoi(text);
      return {f, f};
    }
    const int a = colon == 0 ? 0 : std::stoi(text.substr(0, colon));
    const int b = colon + 1 == text.size() ? -1 : std::stoi(text.substr(colon + 1));
    return {a, b};
  } catch (const std::exception&) {
    throw ParameterError("simulate: --frames '" + text +
                         "'; expected A:B, A: or A (frame indices)");
  }
}

}  // namespace

Command add_simulate_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("simulate", "re-run the excavation in LS-DEM, frame by frame");
  struct Options {
    std::string project, params, out, frames, checkpoint;
    int threads = 0;
    bool json = false, no_checkpoint = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--project", o->project, "a tracked project (burrow-cli track)")->required();
  cmd->add_option("--threads", o->threads, "worker threads (default: every core)");
  cmd->add_option("--frames", o->frames, "frames to store, A:B (frame 0: the reference packing)");
  cmd->add_option("--params", o->params, "TOML parameters (dem.*, bonds.*) to use and store");
  cmd->add_option("--out", o->out, "the project to write (default: --project itself)");
  cmd->add_option("--checkpoint", o->checkpoint,
                  "checkpoint file (default: OUT.checkpoint); an existing one is resumed");
  cmd->add_flag("--no-checkpoint", o->no_checkpoint, "keep no checkpoint");
  cmd->add_flag("--json", o->json, "print a per-frame report as JSON");
  return {cmd, [o, &global] {
            TerminalProgress sink(global.verbosity(), CancelToken{});
            Progress progress = sink.progress();
            const auto started = std::chrono::steady_clock::now();
            const std::string out = o->out.empty() ? o->project : o->out;
            const std::string checkpoint =
                o->no_checkpoint ? std::string()
                                 : (o->checkpoint.empty() ? out + ".checkpoint" : o->checkpoint);
            std::vector<NamedPath> inputs{{"--params", o->params}};
            if (out != o->project)
              inputs.push_back({"--project", o->project});
            refuse_overwriting("simulate", inputs, {{"--out", out}, {"--checkpoint", checkpoint}});
            const ProjectUpdate update("simulate", out);
            Project project = io::load_project(o->project, progress.sub_range(0, 0.01));
            {
              std::vector<NamedPath> scans = scans_of(project);
              scans.push_back({"--project", o->project});
              refuse_overwriting("simulate", scans, {{"--checkpoint", checkpoint}});
            }
            const Parameters parameters =
                o->params.empty() ? project.parameters : load_parameters(o->params);
            dem::SimulateOptions options;
            options.threads = o->threads;
            if (!o->frames.empty())
              std::tie(options.first_frame, options.last_frame) = parse_frames(o->frames);
            options.checkpoint = checkpoint;
            dem::SimulateResult result;
            try {
              result = dem::run_simulate_stage(project, parameters, options,
                                               progress.sub_range(0.01, 0.98));
            } catch (const Cancelled&) {
              // The project is untouched, but the run is not lost: say where it can resume.
              sink.finish();
              if (options.checkpoint.empty())
                std::cerr << "burrow-cli: cancelled; nothing was written\n";
              else
                std::cerr << "burrow-cli: cancelled; " << out
                          << " is unchanged; the run is checkpointed in "
                          << options.checkpoint.string() << " and the same command resumes it\n";
              return 130;
            }
            nlohmann::json j{{"project", out},
                             {"bodies", result.bodies},
                             {"dropped_non_physical", result.dropped_non_physical},
                             {"without_avatar", result.without_avatar},
                             {"contracted", result.contracted},
                             {"worst_overlap_before_mm", result.worst_overlap_before * 1e3},
                             {"worst_overlap_after_mm", result.worst_overlap_after * 1e3},
                             {"time_step_s", result.time_step},
                             {"kinetic_energy_threshold_J", result.kinetic_energy_threshold},
                             {"resumed", result.resumed},
                             {"total_steps", result.total_steps},
                             {"relaxation_steps", result.relaxation_steps},
                             {"relaxed_overlap_um", result.relaxed_overlap * 1e6},
                             {"relaxation_converged", result.relaxation_converged},
                             {"bonds_created", result.bonds_created},
                             {"frames", nlohmann::json::array()}};
            for (std::size_t k = 0; k < result.report.size(); ++k) {
              const dem::SimulatedFrame& f = result.report[k];
              const SimulationFrame& s = result.frames[k];
              std::size_t intact = 0;
              for (const BondRecord& b : s.bonds)
                intact += b.intact ? 1 : 0;
              j["frames"].push_back({{"index", f.frame_index},
                                     {"removed", f.removed},
                                     {"grains", s.grain_rows.size()},
                                     {"steps", f.steps},
                                     {"kinetic_energy_J", f.kinetic_energy},
                                     {"unbalanced_force_ratio", f.unbalanced_force_ratio},
                                     {"converged", f.converged},
                                     {"contacts", s.contacts.size()},
                                     {"intact_bonds", intact},
                                     {"largest_contact_nodes", f.largest_contact_nodes},
                                     {"contact_step_ratio", f.contact_step_ratio},
                                     {"seconds", f.seconds}});
            }
            dem::apply_simulate_result(project, std::move(result), parameters);
            update.save(project, progress.sub_range(0.98, 1));
            if (!options.checkpoint.empty())
              dem::remove_checkpoint(options.checkpoint);
            sink.finish();
            j["seconds"] =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
            if (o->json) {
              std::cout << j.dump(1) << "\n";
            } else if (global.verbosity() != Verbosity::quiet) {
              std::cout << "simulated " << j["frames"].size() << " frames of " << j["bodies"]
                        << " grains in " << j["seconds"].get<double>() << " s (dt "
                        << j["time_step_s"].get<double>() << " s)\n";
              if (j["relaxation_steps"].get<std::int64_t>() > 0)
                std::cout << "  relaxed start: " << j["relaxation_steps"]
                          << " steps without bonds, deepest overlap left "
                          << j["relaxed_overlap_um"].get<double>() << " um"
                          << (j["relaxation_converged"].get<bool>() ? "" : " (not at rest)") << ", "
                          << j["bonds_created"] << " bonds formed\n";
              for (const auto& f : j["frames"])
                std::cout << "  frame " << f["index"] << ": " << f["removed"] << " removed, "
                          << f["steps"] << " steps, KE " << f["kinetic_energy_J"].get<double>()
                          << " J, unbalanced " << f["unbalanced_force_ratio"].get<double>()
                          << (f["converged"].get<bool>() ? "" : " (not converged)") << "\n";
            }
            return 0;
          }};
}

}  // namespace burrow::cli
