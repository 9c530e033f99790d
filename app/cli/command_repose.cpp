// repose: the angle-of-repose validation — a pile simulated in LS-DEM and measured.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "burrow/dem/pile.h"
#include "burrow/error.h"
#include "burrow/io/project_file.h"
#include "burrow/params/parameters_io.h"
#include "commands.h"
#include "output_guard.h"
#include "project_update.h"

namespace burrow::cli {

Command add_repose_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "repose",
      "simulate a pile (grains falling from a column onto a plate) and measure its "
      "angle of repose; writes the pile as a project");
  struct Options {
    std::string out, params;
    dem::PileOptions pile;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--out", o->out, "the pile's project (.burrow)")->required();
  cmd->add_option("--grains", o->pile.grains, "grains in the pile")->capture_default_str();
  cmd->add_option("--seed", o->pile.seed, "random seed")->check(seed_number)->capture_default_str();
  cmd->add_option("--diameter-mm", o->pile.grain_diameter_mm, "mean volume-equivalent diameter")
      ->capture_default_str();
  cmd->add_option("--nodes", o->pile.nodes, "surface nodes per grain")->capture_default_str();
  cmd->add_option("--column-radius", o->pile.column_radius_diameters,
                  "radius of the column the grains fall from, in diameters")
      ->capture_default_str();
  cmd->add_option("--fall-damping", o->pile.fall_damping,
                  "global damping (1/s) while the grains fall; 0: dem.global_damping throughout")
      ->capture_default_str();
  cmd->add_flag("--cohesion", o->pile.cohesion, "moisture bonds on (bonds.* parameters)");
  cmd->add_option("--max-steps", o->pile.max_steps, "steps at most")->capture_default_str();
  cmd->add_option("--threads", o->pile.threads, "threads (0: every core)")->capture_default_str();
  cmd->add_option("--params", o->params, "TOML parameters (dem.*, bonds.*)");
  cmd->add_flag("--json", o->json, "print the measurement as JSON");
  return {cmd, [o, &global] {
            refuse_overwriting("repose", {{"--params", o->params}}, {{"--out", o->out}});
            const ProjectUpdate update("repose", o->out);
            const Parameters parameters =
                o->params.empty() ? Parameters{} : load_parameters(o->params);
            TerminalProgress sink(global.verbosity(), CancelToken{});
            Progress progress = sink.progress();
            dem::PileResult r = dem::run_pile(parameters, o->pile, progress.sub_range(0, 0.97));
            update.save(r.project, progress.sub_range(0.97, 1));
            sink.finish();
            constexpr double degrees = 180 / std::numbers::pi;
            const auto& m = r.measurement;
            const auto number = [](double v) {
              return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
            };
            nlohmann::json sections = nlohmann::json::array();
            for (const auto& s : m.sections) {
              sections.push_back({{"azimuth_deg", s.azimuth_rad * degrees},
                                  {"points", s.points.size()},
                                  {"left_deg", number(s.angle_rad[0] * degrees)},
                                  {"right_deg", number(s.angle_rad[1] * degrees)}});
            }
            const nlohmann::json j{{"project", o->out},
                                   {"grains", o->pile.grains},
                                   {"steps", r.steps},
                                   {"time_step_s", r.time_step},
                                   {"converged", r.converged},
                                   {"kinetic_energy_J", r.kinetic_energy},
                                   {"kinetic_energy_threshold_J", r.kinetic_energy_threshold},
                                   {"unbalanced_force_ratio", r.unbalanced_force_ratio},
                                   {"angle_of_repose_deg", number(m.mean_angle_rad * degrees)},
                                   {"angle_std_deg", m.std_angle_rad * degrees},
                                   {"flanks", m.flanks},
                                   {"height_mm", (m.top_z - m.base_z) * 1e3},
                                   {"seconds", r.seconds},
                                   {"sections", sections}};
            if (o->json) {
              std::cout << j.dump(1) << "\n";
            } else if (global.verbosity() != Verbosity::quiet) {
              std::printf(
                  "wrote %s: %zu grains, %lld steps (%s), angle of repose %.1f° ± %.1f° "
                  "over %zu flanks, %.1f s\n",
                  o->out.c_str(), o->pile.grains, static_cast<long long>(r.steps),
                  r.converged ? "at rest" : "not at rest: raise --max-steps",
                  m.mean_angle_rad * degrees, m.std_angle_rad * degrees, m.flanks, r.seconds);
            }
            return 0;
          }};
}

}  // namespace burrow::cli
