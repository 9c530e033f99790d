// Avatars at the paper's grain size: 16 voxels of radius at 70 µm (notes/science.md).
//
//   build/release/bin/burrow_benchmarks --benchmark_filter=Avatar
//
// A 4 × 4 × 4 lattice of touching balls of radius 16 voxels (64 grains) stands for a
// patch of the sample; 60,000 / `grains_per_s` extrapolates to the paper's sample (s).

#include <benchmark/benchmark.h>

#include <cmath>

#include "burrow/avatar/build_avatars.h"
#include "burrow/avatar/contraction.h"
#include "burrow/segment/label_contacts.h"
#include "burrow/segment/label_statistics.h"

namespace {

constexpr double voxel = 7e-5;

burrow::Volume ball_lattice(double radius, int per_axis) {
  const double pitch = 2 * radius - 1;  // a little overlap, split by the lattice planes
  const auto n = static_cast<std::int64_t>(std::ceil(pitch * per_axis + 4));
  burrow::Volume v =
      burrow::Volume::allocate({n, n, n}, {voxel, voxel, voxel}, burrow::VoxelType::uint32);
  auto out = v.as<std::uint32_t>();
  std::size_t at = 0;
  for (std::int64_t k = 0; k < n; ++k)
    for (std::int64_t j = 0; j < n; ++j)
      for (std::int64_t i = 0; i < n; ++i, ++at) {
        const std::int64_t ijk[3] = {i, j, k};
        int cell[3];
        double d2 = 0;
        bool inside = true;
        for (int d = 0; d < 3; ++d) {
          cell[d] = static_cast<int>(std::floor((double(ijk[d]) - 2) / pitch));
          if (cell[d] < 0 || cell[d] >= per_axis)
            inside = false;
          const double c = 2 + pitch * (cell[d] + 0.5);
          d2 += (double(ijk[d]) - c) * (double(ijk[d]) - c);
        }
        if (inside && d2 < radius * radius)
          out[at] =
              static_cast<std::uint32_t>(1 + cell[0] + per_axis * (cell[1] + per_axis * cell[2]));
      }
  return v;
}

void BM_AvatarsPaperGrainSize(benchmark::State& state) {
  const burrow::Volume labels = ball_lattice(16, 4);
  const burrow::GrainTable grains = burrow::segment::measure_labels(labels, 2650);
  burrow::Parameters p;
  p.avatar.surface_nodes = state.range(0);
  std::size_t built = 0;
  for (auto _ : state) {
    auto b = burrow::avatar::build_avatars(labels, grains, p);
    built = b.avatars.size();
    benchmark::DoNotOptimize(b.avatars.phi.data());
  }
  state.counters["grains"] = double(built);
  state.counters["grains_per_s"] =
      benchmark::Counter(double(built), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_AvatarsPaperGrainSize)->Arg(500)->Arg(2000)->Unit(benchmark::kMillisecond);

void BM_ContactsAndContraction(benchmark::State& state) {
  const burrow::Volume labels = ball_lattice(16, 4);
  const burrow::GrainTable grains = burrow::segment::measure_labels(labels, 2650);
  const auto build = burrow::avatar::build_avatars(labels, grains, burrow::Parameters{});
  for (auto _ : state) {
    const auto contacts = burrow::segment::find_label_contacts(labels);
    burrow::AvatarSet avatars = build.avatars;
    const auto result = burrow::avatar::contract_overlapping(avatars, contacts, 0.05);
    state.counters["pairs"] = double(result.pairs_checked);
  }
}
BENCHMARK(BM_ContactsAndContraction)->Unit(benchmark::kMillisecond);

}  // namespace
