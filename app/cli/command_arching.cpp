// arching: the paper's key finding on a synthetic excavation — a tunnel dug frame by frame
// into a settled packing, forces on its surface grains against far grains at equal depth.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "burrow/dem/arching.h"
#include "burrow/error.h"
#include "burrow/io/project_file.h"
#include "burrow/params/parameters_io.h"
#include "commands.h"
#include "output_guard.h"
#include "project_update.h"

namespace burrow::cli {

Command add_arching_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "arching",
      "dig a tunnel into a settled synthetic packing frame by frame, re-run each frame to "
      "equilibrium and compare forces on the tunnel's surface grains with far grains at "
      "the same depth; writes the run as a project");
  struct Options {
    std::string out, params;
    dem::ArchingOptions arching;
    double radius_mm = 2.8, surface_mm = 2.8, far_mm = 10;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--out", o->out, "the run's project (.burrow)")->required();
  cmd->add_option("--grains", o->arching.grains, "grains in the packing")->capture_default_str();
  cmd->add_option("--nodes", o->arching.nodes, "surface nodes per grain")->capture_default_str();
  cmd->add_option("--settle-steps", o->arching.settle_steps, "steps settling the packing")
      ->capture_default_str();
  cmd->add_option("--seed", o->arching.seed, "packing seed")
      ->check(seed_number)
      ->capture_default_str();
  cmd->add_option("--frames", o->arching.frames, "excavation frames")->capture_default_str();
  cmd->add_option("--radius-mm", o->radius_mm, "tunnel radius (grain centres within are dug)")
      ->capture_default_str();
  cmd->add_option("--angle", o->arching.digging_angle_deg, "digging angle below horizontal (°)")
      ->capture_default_str();
  cmd->add_option("--depth", o->arching.depth_fraction,
                  "the tunnel ends this fraction of the sand's height down")
      ->capture_default_str();
  cmd->add_option("--surface-mm", o->surface_mm,
                  "kept grains within this centre distance of a dug one line the tunnel")
      ->capture_default_str();
  cmd->add_option("--far-mm", o->far_mm, "grains farther than this from every dug one are far")
      ->capture_default_str();
  cmd->add_option("--threads", o->arching.threads, "threads (0: every core)")
      ->capture_default_str();
  cmd->add_option("--params", o->params, "TOML parameters (dem.*, bonds.*)");
  cmd->add_flag("--json", o->json, "print the per-frame figures as JSON");
  return {
      cmd, [o, &global] {
        refuse_overwriting("arching", {{"--params", o->params}}, {{"--out", o->out}});
        const ProjectUpdate update("arching", o->out);
        const Parameters parameters = o->params.empty() ? Parameters{} : load_parameters(o->params);
        dem::ArchingOptions a = o->arching;
        a.tunnel_radius = o->radius_mm * 1e-3;
        a.surface_distance = o->surface_mm * 1e-3;
        a.far_distance = o->far_mm * 1e-3;
        TerminalProgress sink(global.verbosity(), CancelToken{});
        Progress progress = sink.progress();
        dem::ArchingResult r = dem::run_arching_check(a, parameters, progress.sub_range(0, 0.98));
        update.save(r.project, progress.sub_range(0.98, 1));
        sink.finish();
        const auto number = [](double v) {
          return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
        };
        nlohmann::json frames = nlohmann::json::array();
        for (std::size_t k = 0; k < r.forces.size(); ++k) {
          const analysis::TunnelForceFrame& f = r.forces[k];
          const dem::SimulatedFrame& s = r.simulation.report[k];
          frames.push_back({{"index", f.frame_index},
                            {"removed_so_far", f.removed_so_far},
                            {"steps", s.steps},
                            {"converged", s.converged},
                            {"kinetic_energy_J", s.kinetic_energy},
                            {"unbalanced_force_ratio", s.unbalanced_force_ratio},
                            {"surface_grains", f.surface_grains},
                            {"far_grains", f.far_grains},
                            {"surface_mean_force_N", f.surface_mean_force},
                            {"far_mean_force_N", f.far_mean_force},
                            {"depth_matched_far_force_N", f.depth_matched_far_force},
                            {"depth_matched_ratio", number(f.depth_matched_ratio)}});
        }
        const nlohmann::json j{{"project", o->out},
                               {"grains", r.simulation.bodies},
                               {"sand_height_mm", r.sand_height * 1e3},
                               {"seconds_settling", r.seconds_settling},
                               {"time_step_s", r.simulation.time_step},
                               {"total_steps", r.simulation.total_steps},
                               {"frames", frames}};
        if (o->json) {
          std::cout << j.dump(1) << "\n";
        } else if (global.verbosity() != Verbosity::quiet) {
          std::printf("wrote %s: %zu grains, sand %.1f mm high\n", o->out.c_str(),
                      r.simulation.bodies, r.sand_height * 1e3);
          for (std::size_t k = 0; k < r.forces.size(); ++k) {
            const analysis::TunnelForceFrame& f = r.forces[k];
            const dem::SimulatedFrame& s = r.simulation.report[k];
            std::printf(
                "frame %d: %zu dug, %lld steps%s; tunnel surface %zu grains %.3g N, far at "
                "the same depth %.3g N: ratio %.2f\n",
                f.frame_index, f.removed_so_far, static_cast<long long>(s.steps),
                s.converged ? "" : " (no equilibrium: dem.max_steps_per_frame)", f.surface_grains,
                f.surface_mean_force, f.depth_matched_far_force, f.depth_matched_ratio);
          }
        }
        return 0;
      }};
}

}  // namespace burrow::cli
