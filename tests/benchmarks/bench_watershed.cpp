// The segmentation's marker watershed against ITK's filters on the same mask.
//
//   build/release/bin/burrow_benchmarks --benchmark_filter=Watershed
//
// A 6 × 6 × 6 lattice of balls of radius 16 voxels (the paper's grains at 70 µm), each
// nudged off the lattice by up to 3 voxels and overlapping its neighbours a little: 216
// grains in 192³ = 7.1 M voxels. ns_per_voxel × 1.9·10⁹ is the watershed of a paper-size
// scan read once (docs/performance.md).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "itk_marker_watershed.h"
#include "segment/marker_watershed.h"

namespace {

constexpr std::int64_t side = 192;

std::vector<std::uint8_t> nudged_lattice() {
  constexpr double radius = 16, pitch = 31;
  std::mt19937 random(3);
  std::uniform_real_distribution<double> nudge(-3, 3);
  std::vector<std::array<double, 3>> centres;
  for (int c = 0; c < 6; ++c)
    for (int b = 0; b < 6; ++b)
      for (int a = 0; a < 6; ++a)
        centres.push_back({3 + pitch * (a + 0.5) + nudge(random),
                           3 + pitch * (b + 0.5) + nudge(random),
                           3 + pitch * (c + 0.5) + nudge(random)});
  std::vector<std::uint8_t> solid(static_cast<std::size_t>(side * side * side), 0);
  for (const auto& c : centres) {
    const auto lo = [&](double x) { return std::max<std::int64_t>(0, std::lround(x - radius)); };
    const auto hi = [&](double x) {
      return std::min<std::int64_t>(side - 1, std::lround(x + radius));
    };
    for (std::int64_t k = lo(c[2]); k <= hi(c[2]); ++k)
      for (std::int64_t j = lo(c[1]); j <= hi(c[1]); ++j)
        for (std::int64_t i = lo(c[0]); i <= hi(c[0]); ++i)
          if (std::hypot(double(i) - c[0], double(j) - c[1], double(k) - c[2]) <= radius)
            solid[static_cast<std::size_t>((k * side + j) * side + i)] = 1;
  }
  return solid;
}

void BM_WatershedBurrow(benchmark::State& state) {
  const std::vector<std::uint8_t> solid = nudged_lattice();
  burrow::segment::detail::Watershed w;  // kept from run to run, as from slab to slab
  for (auto _ : state) {
    const auto mask = w.solid_mask({side, side, side});
    std::copy(solid.begin(), solid.end(), mask.begin());
    burrow::segment::detail::marker_watershed(w, 1.5);
    benchmark::DoNotOptimize(w.labels.data());
  }
  state.counters["grains"] = double(w.markers);
  state.counters["ns_per_voxel"] = benchmark::Counter(
      double(side * side * side) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_WatershedBurrow)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_WatershedITK(benchmark::State& state) {
  const std::vector<std::uint8_t> solid = nudged_lattice();
  std::size_t markers = 0;
  for (auto _ : state) {
    const auto result = burrow::test::itk_marker_watershed(solid, {side, side, side}, 1.5);
    markers = result.markers;
    benchmark::DoNotOptimize(result.labels.data());
  }
  state.counters["grains"] = double(markers);
  state.counters["ns_per_voxel"] = benchmark::Counter(
      double(side * side * side) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_WatershedITK)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
