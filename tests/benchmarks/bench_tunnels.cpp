// Tunnel analysis of the real Experiment 1 data (tests/data/exp1-removals.csv).
//
//   build/release/bin/burrow_benchmarks --benchmark_filter=Tunnel
//
// Detection of every tunnel, the re-derivation after one knot edit (what the app's knot
// editor does while dragging) on the longest tunnel, and the statistics of all of them (what
// `tunnels --json` and the app's Plots panel compute), tube radii included.

#include <benchmark/benchmark.h>

#include <algorithm>

#include "burrow/io/removal_import.h"
#include "burrow/tunnel/statistics.h"
#include "burrow/tunnel/tunnels.h"

namespace {

const burrow::Project& experiment1() {
  static const burrow::Project p = burrow::io::project_from_removals(
      burrow::io::read_removal_csv(BURROW_TEST_DATA "/exp1-removals.csv", 0.14e-3));
  return p;
}

void BM_TunnelDetectionExperiment1(benchmark::State& state) {
  const burrow::Project& p = experiment1();
  std::size_t found = 0;
  for (auto _ : state)
    found = burrow::tunnel::detect_tunnels(p.grains, p.excavation, p.parameters.tunnel).size();
  state.counters["tunnels"] = double(found);
}
BENCHMARK(BM_TunnelDetectionExperiment1)->Unit(benchmark::kMillisecond);

void BM_KnotEditRederive(benchmark::State& state) {
  const burrow::Project& p = experiment1();
  auto tunnels = burrow::tunnel::detect_tunnels(p.grains, p.excavation, p.parameters.tunnel);
  auto longest =
      *std::max_element(tunnels.begin(), tunnels.end(), [](const auto& a, const auto& b) {
        return a.samples.back().arc_length < b.samples.back().arc_length;
      });
  for (auto _ : state) {
    longest.knots[2][0] += 1e-6;
    burrow::tunnel::derive_tunnel(longest, p.grains, p.excavation, p.parameters.tunnel);
  }
  state.counters["knots"] = double(longest.knots.size());
}
BENCHMARK(BM_KnotEditRederive)->Unit(benchmark::kMillisecond);

void BM_TunnelStatisticsExperiment1(benchmark::State& state) {
  burrow::Project p = experiment1();
  p.tunnels = burrow::tunnel::detect_tunnels(p.grains, p.excavation, p.parameters.tunnel);
  std::size_t summaries = 0;
  for (auto _ : state)
    summaries = burrow::tunnel::tunnel_statistics(p).tunnels.size();
  state.counters["tunnels"] = double(summaries);
}
BENCHMARK(BM_TunnelStatisticsExperiment1)->Unit(benchmark::kMillisecond);

void BM_TubeRadiiExperiment1(benchmark::State& state) {
  const burrow::Project& p = experiment1();
  const auto tunnels = burrow::tunnel::detect_tunnels(p.grains, p.excavation, p.parameters.tunnel);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        burrow::tunnel::tube_radii(tunnels, p.grains, p.excavation, p.parameters.tunnel));
}
BENCHMARK(BM_TubeRadiiExperiment1)->Unit(benchmark::kMillisecond);

}  // namespace
