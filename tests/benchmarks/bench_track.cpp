// Removal detection at the paper's scale: 60,000 grains and frames of 2.3·10⁸ voxels
// (140 µm), the whole track stage end to end, frames read from disk.
//
//   build/release/bin/burrow_benchmarks --benchmark_filter=Track
//
// The grains are spheres (the stage's cost per frame does not depend on the avatars; their
// level sets are sampled once, for the reference model). The frame is the reference model
// rendered through a 0.3° rotation with noise, written once as uint16 HDF5 (which, unlike
// TIFF, keeps the origin); the series is
// that file linked under FRAMES names, so the figures include reading every frame.

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>

#include "burrow/io/volume_io.h"
#include "burrow/track/track_stage.h"

namespace {

namespace fs = std::filesystem;

// Spheres of 1.05 mm on a cubic lattice 2.2 mm apart, `grains` of them in a box.
burrow::GrainTable sphere_grains(std::size_t grains) {
  burrow::GrainTable g;
  g.resize(grains);
  const auto side = static_cast<std::size_t>(std::ceil(std::cbrt(double(grains) * 1.5)));
  for (std::size_t r = 0; r < grains; ++r) {
    const std::size_t i = r % side, j = (r / side) % side, k = r / (side * side);
    g.id[r] = static_cast<std::uint32_t>(r + 1);
    g.centroid[r] = {2.2e-3 * double(i + 1), 2.2e-3 * double(j + 1), 2.2e-3 * double(k + 1)};
    g.equivalent_radius[r] = g.radius[r] = 1.05e-3;
  }
  return g;
}

void BM_TrackPaperScale(benchmark::State& state) {
  const auto grains = static_cast<std::size_t>(state.range(0));
  const auto frames = static_cast<int>(state.range(1));
  const double voxel = 0.14e-3;
  const burrow::GrainTable table = sphere_grains(grains);
  burrow::Project project;
  project.grains = table;
  const fs::path dir = fs::temp_directory_path() / "burrow-bench-track";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::size_t frame_voxels = 0;
  {
    burrow::track::ReferenceOptions o;
    o.spacing = voxel;
    o.core_erosion = voxel;
    const auto t0 = std::chrono::steady_clock::now();
    const burrow::track::ReferenceModel m = burrow::track::build_reference_model(table, {}, o);
    const auto t1 = std::chrono::steady_clock::now();
    const burrow::track::ReferencePyramid pyramid = burrow::track::make_reference_pyramid(m, {});
    const auto t2 = std::chrono::steady_clock::now();
    state.counters["reference_model_s"] = std::chrono::duration<double>(t1 - t0).count();
    state.counters["pyramid_s"] = std::chrono::duration<double>(t2 - t1).count();
    const auto& l = m.lattice;
    burrow::Volume frame =
        burrow::Volume::allocate(l.dims, {voxel, voxel, voxel}, burrow::VoxelType::uint16);
    frame.origin = l.origin;
    auto v = frame.as<std::uint16_t>();
    frame_voxels = v.size();
    // The frame sees the model through a small rotation about the lattice's centre.
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(0.3 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized())
            .toRotationMatrix();
    const Eigen::Vector3d c(l.origin[0] + 0.5 * double(l.dims[0]) * voxel,
                            l.origin[1] + 0.5 * double(l.dims[1]) * voxel,
                            l.origin[2] + 0.5 * double(l.dims[2]) * voxel);
    std::mt19937 rng(1);
    std::normal_distribution<float> noise(0, 2000);
    for (std::int64_t k = 0; k < l.dims[2]; ++k)
      for (std::int64_t j = 0; j < l.dims[1]; ++j)
        for (std::int64_t i = 0; i < l.dims[0]; ++i) {
          const Eigen::Vector3d x(l.origin[0] + double(i) * voxel, l.origin[1] + double(j) * voxel,
                                  l.origin[2] + double(k) * voxel);
          const Eigen::Vector3d y = r * (x - c) + c;
          const Eigen::Vector3d g =
              (y - Eigen::Vector3d(l.origin[0], l.origin[1], l.origin[2])) / voxel;
          const auto gi = static_cast<std::int64_t>(std::lround(g.x())),
                     gj = static_cast<std::int64_t>(std::lround(g.y())),
                     gk = static_cast<std::int64_t>(std::lround(g.z()));
          float s = 0;
          if (gi >= 0 && gj >= 0 && gk >= 0 && gi < l.dims[0] && gj < l.dims[1] && gk < l.dims[2])
            s = m.solid(static_cast<std::size_t>(gi + l.dims[0] * (gj + l.dims[1] * gk)));
          v[static_cast<std::size_t>(i + l.dims[0] * (j + l.dims[1] * k))] =
              static_cast<std::uint16_t>(
                  std::clamp(12000.0f + 24000.0f * s + noise(rng), 0.0f, 65535.0f));
        }
    burrow::io::write_volume(frame, dir / "frame-001.h5");  // HDF5 keeps the origin
    for (int f = 2; f <= frames; ++f) {
      char name[32];
      std::snprintf(name, sizeof name, "frame-%03d.h5", f);
      fs::create_symlink(dir / "frame-001.h5", dir / name);
    }
  }
  const burrow::track::FrameSeries series = burrow::track::find_frames(dir);
  burrow::track::TrackResult result;
  for (auto _ : state)
    result = burrow::track::run_track_stage(project, series, project.parameters);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  double per_frame = 0;
  for (const auto& f : result.frames)
    per_frame += f.seconds;
  state.counters["frames"] = double(result.frames.size());
  state.counters["frame_voxels"] = double(frame_voxels);
  state.counters["s_per_frame"] = per_frame / double(result.frames.size());
  state.counters["total_s"] = result.seconds;
  state.counters["removed"] = double(result.removed);
  state.counters["peak_rss_GB"] = double(usage.ru_maxrss) / (1024.0 * 1024.0);
  fs::remove_all(dir);
}
BENCHMARK(BM_TrackPaperScale)
    ->Args({60000, 3})
    ->Args({60000, 52})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
