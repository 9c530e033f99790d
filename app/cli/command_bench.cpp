// bench dem: simulation throughput on a settled frustum packing.

#include <iostream>
#include <nlohmann/json.hpp>

#include "burrow/dem/benchmark.h"
#include "commands.h"

namespace burrow::cli {

Command add_bench_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("bench", "measure the speed of a stage");
  cmd->require_subcommand(1);
  auto* dem_cmd = cmd->add_subcommand(
      "dem", "simulation throughput on a settled frustum packing of sand-like grains");
  struct Options {
    dem::DemBenchmarkOptions bench;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  dem_cmd->add_option("--grains", o->bench.grains, "grains in the packing")->capture_default_str();
  dem_cmd->add_option("--nodes", o->bench.nodes, "surface nodes per grain")->capture_default_str();
  dem_cmd->add_option("--threads", o->bench.threads, "worker threads (0: every core)")
      ->capture_default_str();
  dem_cmd->add_option("--settle-steps", o->bench.settle_steps, "steps before timing")
      ->capture_default_str();
  dem_cmd->add_option("--steps", o->bench.timed_steps, "timed steps")->capture_default_str();
  dem_cmd->add_option("--seed", o->bench.seed, "packing seed")
      ->check(seed_number)
      ->capture_default_str();
  dem_cmd->add_option("--also-threads", o->bench.also_threads,
                      "after the timed window, time one more on each of these thread counts");
  dem_cmd->add_option("--export-packing", o->bench.export_packing,
                      "write the settled packing as CSV for another code, and time it without "
                      "bonds or side wall");
  dem_cmd->add_flag("--both-ways", o->bench.both_ways,
                    "after the timed window, time one more with both-way node tests");
  dem_cmd->add_flag("--json", o->json, "print the figures as JSON");
  return {cmd, [o, &global] {
            TerminalProgress sink(global.verbosity(), CancelToken{});
            const dem::DemBenchmarkResult r = dem::run_dem_benchmark(o->bench, sink.progress());
            sink.finish();
            nlohmann::json also = nlohmann::json::array();
            for (const auto& [threads, rate] : r.also_threads)
              also.push_back({{"threads", threads}, {"grain_steps_per_s", rate}});
            nlohmann::json j{{"grains", r.grains},
                             {"also_threads", also},
                             {"nodes", r.nodes},
                             {"threads", r.threads},
                             {"grain_steps_per_s", r.grain_steps_per_s},
                             {"ns_per_node_test", r.ns_per_node_test},
                             {"node_tests_per_grain_step", r.node_tests_per_grain_step},
                             {"contacts_per_grain", r.contacts_per_grain},
                             {"bytes_per_grain", r.bytes_per_grain},
                             {"time_step_s", r.time_step},
                             {"seconds_building", r.seconds_building},
                             {"seconds_settling", r.seconds_settling},
                             {"seconds_timed", r.seconds_timed}};
            if (!o->bench.export_packing.empty())
              j["plain"] = {{"grain_steps_per_s", r.plain_grain_steps_per_s},
                            {"node_tests_per_grain_step", r.plain_node_tests_per_grain_step},
                            {"contacts_per_grain", r.plain_contacts_per_grain},
                            {"packing", o->bench.export_packing.string()}};
            if (o->bench.both_ways)
              j["both_ways"] = {
                  {"grain_steps_per_s", r.both_ways_grain_steps_per_s},
                  {"node_tests_per_grain_step", r.both_ways_node_tests_per_grain_step}};
            if (o->json) {
              std::cout << j.dump(1) << "\n";
            } else {
              std::cout << r.grains << " grains x " << r.nodes << " nodes, " << r.threads
                        << " threads: " << r.grain_steps_per_s << " grain-steps/s, "
                        << r.ns_per_node_test << " ns per node test, " << r.bytes_per_grain
                        << " bytes per grain, " << r.contacts_per_grain << " contacts per grain\n";
              if (!o->bench.export_packing.empty())
                std::cout << "without bonds or side wall: " << r.plain_grain_steps_per_s
                          << " grain-steps/s, " << r.plain_contacts_per_grain
                          << " contacts per grain; packing in " << o->bench.export_packing.string()
                          << "\n";
              if (o->bench.both_ways)
                std::cout << "both-way node tests: " << r.both_ways_grain_steps_per_s
                          << " grain-steps/s, " << r.both_ways_node_tests_per_grain_step
                          << " node tests per grain-step\n";
            }
            return 0;
          }};
}

}  // namespace burrow::cli
