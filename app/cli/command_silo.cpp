// silo: the SI's second validation — a silo's floor opened by holes of increasing size.

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "burrow/dem/silo.h"
#include "burrow/error.h"
#include "burrow/params/parameters_io.h"
#include "commands.h"

namespace burrow::cli {

Command add_silo_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "silo",
      "fill a silo in LS-DEM, open holes of increasing size in its floor and count the "
      "grains that fall through (dry grains flow, cohesive ones arch)");
  struct Options {
    std::string params;
    dem::SiloOptions silo;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  o->silo.fill.grains = 300;
  o->silo.fill.nodes = 150;
  cmd->add_option("--grains", o->silo.fill.grains, "grains in the silo")->capture_default_str();
  cmd->add_option("--nodes", o->silo.fill.nodes, "surface nodes per grain")->capture_default_str();
  cmd->add_option("--seed", o->silo.fill.seed, "random seed")
      ->check(seed_number)
      ->capture_default_str();
  cmd->add_option("--diameter-mm", o->silo.fill.grain_diameter_mm, "mean grain diameter")
      ->capture_default_str();
  cmd->add_option("--radius-mm", o->silo.silo_radius_mm, "the silo's radius")
      ->capture_default_str();
  cmd->add_option("--holes-mm", o->silo.hole_diameters_mm, "hole diameters, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--time-s", o->silo.discharge_time_s, "simulated seconds each hole is open")
      ->capture_default_str();
  cmd->add_flag("--cohesion", o->silo.fill.cohesion, "moist grains (bonds.* parameters)");
  cmd->add_option("--threads", o->silo.fill.threads, "threads (0: every core)")
      ->capture_default_str();
  cmd->add_option("--params", o->params, "TOML parameters (dem.*, bonds.*)");
  cmd->add_flag("--json", o->json, "print the runs as JSON");
  return {
      cmd, [o, &global] {
        const Parameters parameters = o->params.empty() ? Parameters{} : load_parameters(o->params);
        TerminalProgress sink(global.verbosity(), CancelToken{});
        const dem::SiloResult r = dem::run_silo(parameters, o->silo, sink.progress());
        sink.finish();
        nlohmann::json runs = nlohmann::json::array();
        for (const auto& run : r.runs) {
          runs.push_back({{"hole_mm", run.hole_diameter_mm},
                          {"hole_diameters", run.hole_diameter_mm / o->silo.fill.grain_diameter_mm},
                          {"discharged", run.discharged},
                          {"fraction", run.fraction},
                          {"arrested", run.arrested},
                          {"steps", run.steps}});
        }
        if (o->json) {
          std::cout << nlohmann::json{{"grains", r.grains},
                                      {"cohesion", r.cohesion},
                                      {"filled_at_rest", r.filled_at_rest},
                                      {"runs", runs},
                                      {"seconds", r.seconds}}
                           .dump(1)
                    << "\n";
        } else if (global.verbosity() != Verbosity::quiet) {
          std::printf("%zu %s grains%s\n  hole (mm)  hole / d  through  fraction  arch\n", r.grains,
                      r.cohesion ? "cohesive" : "dry",
                      r.filled_at_rest ? "" : " (the fill did not come to rest)");
          for (const auto& run : r.runs) {
            std::printf("  %9.2f  %8.2f  %7zu  %8.2f  %s\n", run.hole_diameter_mm,
                        run.hole_diameter_mm / o->silo.fill.grain_diameter_mm, run.discharged,
                        run.fraction, run.arrested ? "yes" : "no");
          }
        }
        return 0;
      }};
}

}  // namespace burrow::cli
