// Streaming volume I/O at scan scale: a 2 GB uint8 stack (2048 × 2048 × 512).
//
//   build/release/bin/burrow_benchmarks --benchmark_filter=Volume
//
// Writes and reads slice by slice through VolumeWriter / VolumeReader, as the pipeline
// does, so memory stays at one slice; `peak_rss_MB` is the process's peak resident set.

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "burrow/io/volume_io.h"

namespace {

namespace fs = std::filesystem;

fs::path bench_path(const char* name) {
  const char* dir = std::getenv("TMPDIR");
  return fs::path(dir != nullptr ? dir : "/tmp") / name;
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

burrow::io::VolumeInfo geometry(std::int64_t slices) {
  burrow::io::VolumeInfo g;
  g.dims = {2048, 2048, slices};
  g.type = burrow::VoxelType::uint8;
  g.spacing = burrow::Vec3{7e-5, 7e-5, 7e-5};
  return g;
}

void write_stack(const fs::path& path, std::int64_t slices) {
  const auto g = geometry(slices);
  auto writer = burrow::io::create_volume(path, g);
  std::vector<std::byte> slice(g.slice_bytes());
  for (std::int64_t z = 0; z < slices; ++z) {
    for (std::size_t i = 0; i < slice.size(); i += 4096)
      slice[i] = static_cast<std::byte>(z + i);
    writer->write_slice(slice);
  }
  writer->finish();
}

void BM_VolumeWrite(benchmark::State& state) {
  const fs::path path = bench_path(state.range(1) == 0 ? "burrow-bench.tif" : "burrow-bench.raw");
  const std::int64_t slices = state.range(0);
  for (auto _ : state)
    write_stack(path, slices);
  const double mb = double(fs::file_size(path)) / 1e6;
  state.counters["MB"] = mb;
  state.counters["MB_per_s"] =
      benchmark::Counter(mb, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["peak_rss_MB"] = peak_rss_mb();
}

void BM_VolumeRead(benchmark::State& state) {
  const fs::path path = bench_path(state.range(1) == 0 ? "burrow-bench.tif" : "burrow-bench.raw");
  if (!fs::exists(path))
    write_stack(path, state.range(0));
  for (auto _ : state) {
    auto reader = burrow::io::open_volume(path);
    std::vector<std::byte> slice(reader->info().slice_bytes());
    for (std::int64_t z = 0; z < reader->info().dims[2]; ++z)
      reader->read_slice(z, slice);
    benchmark::DoNotOptimize(slice.data());
  }
  const double mb = double(fs::file_size(path)) / 1e6;
  state.counters["MB"] = mb;
  state.counters["MB_per_s"] =
      benchmark::Counter(mb, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["peak_rss_MB"] = peak_rss_mb();
  fs::remove(path);
  fs::remove(fs::path(path.string() + ".json"));
}

// {slices, format (0 TIFF stack, 1 raw)}: 512 slices of 2048² = 2.1 GB.
BENCHMARK(BM_VolumeWrite)
    ->Args({512, 0})
    ->Args({512, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK(BM_VolumeRead)
    ->Args({512, 0})
    ->Args({512, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
