// forces: contact forces on the grains lining the tunnels against those far from them.

#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "burrow/analysis/tunnel_forces.h"
#include "burrow/error.h"
#include "burrow/io/project_file.h"
#include "commands.h"

namespace burrow::cli {

Command add_forces_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "forces", "mean contact force on tunnel-surface grains vs far grains, per simulated frame");
  struct Options {
    std::string project;
    double surface_mm = -1, far_mm = 10;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--project", o->project, "a simulated project (burrow-cli simulate)")->required();
  cmd->add_option("--surface-mm", o->surface_mm,
                  "centre distance to an excavated grain that makes a tunnel-surface grain "
                  "(default: tunnel.surface_distance_mm)");
  cmd->add_option("--far-mm", o->far_mm,
                  "grains farther than this from every excavated grain "
                  "are far")
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "print the frames as JSON");
  return {
      cmd, [o, &global] {
        TerminalProgress sink(global.verbosity(), CancelToken{});
        const Project project = io::load_project(o->project, sink.progress());
        sink.finish();
        const double surface_mm =
            o->surface_mm >= 0 ? o->surface_mm : project.parameters.tunnel.surface_distance_mm;
        if (!(surface_mm > 0) || !(o->far_mm > surface_mm) || !std::isfinite(o->far_mm))
          throw ParameterError("forces: --surface-mm " + std::to_string(surface_mm) +
                               " and --far-mm " + std::to_string(o->far_mm) +
                               "; expected 0 < surface < far");
        if (project.simulation_frames.empty())
          throw ParameterError("forces: " + o->project +
                               " has no simulation frames; run burrow-cli simulate first");
        const auto frames = analysis::tunnel_forces(project, surface_mm * 1e-3, o->far_mm * 1e-3);
        nlohmann::json j{
            {"surface_mm", surface_mm}, {"far_mm", o->far_mm}, {"frames", nlohmann::json::array()}};
        const auto number = [](double v) {
          return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
        };
        for (const auto& f : frames)
          j["frames"].push_back({{"index", f.frame_index},
                                 {"removed_so_far", f.removed_so_far},
                                 {"surface_grains", f.surface_grains},
                                 {"far_grains", f.far_grains},
                                 {"surface_mean_force_N", f.surface_mean_force},
                                 {"far_mean_force_N", f.far_mean_force},
                                 {"ratio", number(f.ratio())},
                                 {"depth_matched_grains", f.depth_matched_grains},
                                 {"depth_matched_far_force_N", f.depth_matched_far_force},
                                 {"depth_matched_ratio", number(f.depth_matched_ratio)}});
        if (o->json) {
          std::cout << j.dump(1) << "\n";
        } else {
          std::cout << "frame  removed  surface  far    surface mN   far mN   ratio  same-depth mN "
                       " ratio\n";
          for (const auto& f : frames)
            std::cout << std::setw(5) << f.frame_index << std::setw(9) << f.removed_so_far
                      << std::setw(9) << f.surface_grains << std::setw(7) << f.far_grains
                      << std::setw(12) << std::setprecision(4) << f.surface_mean_force * 1e3
                      << std::setw(10) << f.far_mean_force * 1e3 << std::setw(8) << f.ratio()
                      << std::setw(15) << f.depth_matched_far_force * 1e3 << std::setw(7)
                      << f.depth_matched_ratio << "\n";
        }
        return 0;
      }};
}

}  // namespace burrow::cli
