// Benchmarks of the project file at the paper's scale (60,000 grains).
//
//   build/release/bin/burrow_benchmarks --benchmark_filter=ProjectFile
//
// Each case builds the project once, then times save_project (atomic: temporary file,
// fsync, rename) and load_project on a file in $TMPDIR (default /tmp). Counters report
// the file size and the throughput.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "burrow/io/project_file.h"

namespace {

namespace fs = std::filesystem;

// A project of `grains` grains with a full grain table, an excavation, and avatars of
// `nodes` surface nodes on an `grid`³ level-set grid (grid 0: no avatars).
burrow::Project make_project(std::size_t grains, std::size_t nodes, std::int64_t grid) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  burrow::Project p;
  p.name = "benchmark";
  burrow::GrainTable& t = p.grains;
  t.resize(grains);
  for (std::size_t r = 0; r < grains; ++r) {
    t.id[r] = static_cast<std::uint32_t>(r + 1);
    t.voxel_count[r] = 18000;
    t.volume[r] = 6.4e-9 * (0.8 + 0.4 * u(rng));
    t.centroid[r] = {u(rng) * 0.1, u(rng) * 0.1, u(rng) * 0.11};
    t.radius[r] = 1.2e-3;
    t.equivalent_radius[r] = 1.15e-3;
  }
  p.excavation.frame_indices.resize(52);
  p.excavation.frame_times_minutes.resize(52);
  for (int f = 0; f < 52; ++f) {
    p.excavation.frame_indices[static_cast<std::size_t>(f)] = f + 1;
    p.excavation.frame_times_minutes[static_cast<std::size_t>(f)] = 10.0 * (f + 1);
  }
  p.excavation.removal_frame.assign(grains, burrow::Excavation::never_removed);
  p.excavation.moved.assign(grains, 0);
  if (grid > 0) {
    std::vector<float> phi(static_cast<std::size_t>(grid * grid * grid));
    for (auto& x : phi)
      x = static_cast<float>(u(rng) - 0.5) * 1e-3f;
    std::vector<std::array<float, 3>> node_values(nodes);
    for (auto& n : node_values)
      n = {float(u(rng)), float(u(rng)), float(u(rng))};
    for (std::size_t r = 0; r < grains; ++r) {
      p.avatars.append(t.id[r], {grid, grid, grid}, 1e-4, {0, 0, 0}, phi, node_values, 1.7e-5,
                       t.centroid[r], {1e-11, 1e-11, 1e-11}, {1, 0, 0, 0});
    }
  }
  return p;
}

fs::path bench_file() {
  const char* dir = std::getenv("TMPDIR");
  return fs::path(dir != nullptr ? dir : "/tmp") / "burrow-bench.burrow";
}

void BM_ProjectSave(benchmark::State& state) {
  const auto project = make_project(static_cast<std::size_t>(state.range(0)),
                                    static_cast<std::size_t>(state.range(1)), state.range(2));
  const fs::path path = bench_file();
  for (auto _ : state) {
    burrow::io::save_project(project, path);
  }
  const auto bytes = static_cast<double>(fs::file_size(path));
  state.counters["file_MB"] = bytes / 1e6;
  state.counters["MB_per_s"] =
      benchmark::Counter(bytes / 1e6, benchmark::Counter::kIsIterationInvariantRate);
  fs::remove(path);
}

void BM_ProjectLoad(benchmark::State& state) {
  const fs::path path = bench_file();
  burrow::io::save_project(make_project(static_cast<std::size_t>(state.range(0)),
                                        static_cast<std::size_t>(state.range(1)), state.range(2)),
                           path);
  std::size_t grains = 0;
  for (auto _ : state) {
    grains = burrow::io::load_project(path).grains.size();
    benchmark::DoNotOptimize(grains);
  }
  const auto bytes = static_cast<double>(fs::file_size(path));
  state.counters["file_MB"] = bytes / 1e6;
  state.counters["MB_per_s"] =
      benchmark::Counter(bytes / 1e6, benchmark::Counter::kIsIterationInvariantRate);
  fs::remove(path);
}

// {grains, nodes per grain, level-set grid edge}: table only; 500 nodes on 16³ grids;
// 500 nodes on 24³ grids (≥ 10 cells per radius with margin, the avatar default).
#define PROJECT_CASES                         \
  Args({60000, 0, 0})                         \
      ->Args({60000, 500, 16})                \
      ->Args({60000, 500, 24})                \
      ->ArgNames({"grains", "nodes", "grid"}) \
      ->Unit(benchmark::kMillisecond)         \
      ->Iterations(3)                         \
      ->UseRealTime()
BENCHMARK(BM_ProjectSave)->PROJECT_CASES;
BENCHMARK(BM_ProjectLoad)->PROJECT_CASES;

}  // namespace
