// Tunnel analysis of the real Experiment 1 data (tests/data/exp1-removals.csv).
//
//   build/release/bin/burrow_benchmarks --benchmark_filter=Tunnel
//
// Detection of every tunnel, and the re-derivation after one knot edit (what the app's knot
// editor does while dragging), on the longest tunnel.

#include <benchmark/benchmark.h>

#include <algorithm>

#include "burrow/io/removal_import.h"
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

}  // namespace
