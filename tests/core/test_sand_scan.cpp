// Container detection and porosity on scans of a known frustum: sand (spheres) in a plastic
// cup with air outside; the geometry recovered to about a voxel, the porosity to a percent.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include "burrow/error.h"
#include "burrow/io/scan_slabs.h"
#include "burrow/io/volume_io.h"
#include "burrow/model/porosity_queries.h"
#include "burrow/segment/container_detection.h"
#include "burrow/segment/denoise.h"
#include "burrow/segment/grain_stage.h"
#include "burrow/segment/porosity.h"
#include "burrow/synth/sphere_packing.h"

namespace burrow::segment {
namespace {

constexpr double voxel = 1e-4;  // 0.1 mm

// A scan of `truth` filled with spheres to `fill` (m): grains 200, pore 70, wall 120 (2
// voxels thick, floor and side), air 20, with Gaussian noise of `noise` grey levels.
Volume scan_of(const Container& truth, double fill, double noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> size(0.6e-3, 0.05e-3);
  std::vector<double> radii(380);
  for (double& r : radii)
    r = size(rng);
  const synth::PackingResult packing = synth::pack_spheres(truth, fill, radii, seed);
  const Index3 dims{140, 136, 110};
  Volume v = Volume::allocate(dims, {voxel, voxel, voxel}, VoxelType::uint8);
  auto out = v.as<std::uint8_t>();
  const double wall = 2 * voxel;
  std::vector<double> grey(out.size(), 20);
  const auto index = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    return static_cast<std::size_t>(i + dims[0] * (j + dims[1] * k));
  };
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i) {
        const double z = double(k) * voxel - truth.axis_center[2];
        const double rho = std::hypot(double(i) * voxel - truth.axis_center[0],
                                      double(j) * voxel - truth.axis_center[1]);
        const double R = synth::frustum_radius(truth, std::clamp(z, 0.0, truth.height));
        if (z >= 0 && rho <= R)
          grey[index(i, j, k)] = 70;
        else if (z >= -wall && rho <= R + wall)
          grey[index(i, j, k)] = 120;
      }
  for (std::size_t g = 0; g < packing.centers.size(); ++g) {
    const Vec3& c = packing.centers[g];
    const double r = packing.radii[g];
    std::int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((c[a] - r) / voxel)));
      hi[a] = std::min<std::int64_t>(dims[a] - 1,
                                     static_cast<std::int64_t>(std::ceil((c[a] + r) / voxel)));
    }
    for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t i = lo[0]; i <= hi[0]; ++i) {
          const double dx = double(i) * voxel - c[0], dy = double(j) * voxel - c[1],
                       dz = double(k) * voxel - c[2];
          if (dx * dx + dy * dy + dz * dz <= r * r && grey[index(i, j, k)] == 70)
            grey[index(i, j, k)] = 200;
        }
  }
  std::normal_distribution<double> grain_noise(0, noise);
  for (std::size_t q = 0; q < out.size(); ++q)
    out[q] =
        static_cast<std::uint8_t>(std::clamp(std::lround(grey[q] + grain_noise(rng)), 0L, 255L));
  return v;
}

// The cup of both tests: a frustum 5 → 6.2 mm in radius over 10 mm, off the scan's centre.
Container cup() {
  Container c;
  c.axis_center = {7.13e-3, 6.71e-3, 0.9e-3};
  c.bottom_radius = 5.0e-3;
  c.top_radius = 6.2e-3;
  c.height = 10e-3;
  return c;
}

// Noise of a third of the grain-pore contrast fills the histogram's valley, so the grains
// cannot be told from the pore; after non-local means they can, and the cup is found again.
TEST(ContainerDetection, ANoisyScanIsFoundOnceDenoised) {
  const Container truth = cup();
  const Volume scan = scan_of(truth, 7e-3, 45, 3);
  EXPECT_THROW((void)detect_container(scan, "noisy.tif"), FileError);
  const NonLocalMeansResult filtered = non_local_means(scan);
  EXPECT_NEAR(filtered.noise_sigma, 45, 0.15 * 45);
  const Container c = detect_container(filtered.denoised, "noisy.tif").container;
  EXPECT_NEAR(c.axis_center[0], truth.axis_center[0], 1.5 * voxel);
  EXPECT_NEAR(c.axis_center[1], truth.axis_center[1], 1.5 * voxel);
  EXPECT_NEAR(c.axis_center[2], truth.axis_center[2], 1.5 * voxel);
  EXPECT_NEAR(c.bottom_radius, truth.bottom_radius, 1.5 * voxel);
}

TEST(ContainerDetection, FindsAFrustumOfSandToAboutAVoxel) {
  const Container truth = cup();
  const Volume scan = scan_of(truth, 7e-3, 6, 3);
  const ContainerDetection d = detect_container(scan, "cup.tif");
  const Container& c = d.container;
  EXPECT_NEAR(c.axis_center[0], truth.axis_center[0], voxel);
  EXPECT_NEAR(c.axis_center[1], truth.axis_center[1], voxel);
  EXPECT_NEAR(c.axis_center[2], truth.axis_center[2], voxel);
  // The radius at the floor and at the sand's top (the fit's range), not beyond it.
  const auto radius_at = [](const Container& k, double z) {
    return k.bottom_radius + (k.top_radius - k.bottom_radius) * (z - k.axis_center[2]) / k.height;
  };
  for (const double z : {truth.axis_center[2], truth.axis_center[2] + 7e-3})
    EXPECT_NEAR(radius_at(c, z), radius_at(truth, z), voxel) << "at z = " << z;
  EXPECT_GE(d.slices, 40u);
  EXPECT_LT(d.rms_residual,
            1.2e-3);  // the farthest grain voxels lie within a grain of the wall
}

TEST(Porosity, GreyLevelPorosityOfTheSandMatchesTheVoxelCount) {
  const Container truth = cup();
  const Volume scan = scan_of(truth, 7e-3, 6, 3);
  const PorosityField f = measure_porosity(scan, {70, 200}, truth, 2e-3);
  // The sand's surface: the spheres fill to 7 mm above the floor, and the top layer is
  // rough by about a grain.
  EXPECT_NEAR(f.sand_top_z, truth.axis_center[2] + 7e-3, 1.2e-3);
  // The truth over the same voxels: inside the container less one voxel, up to the top.
  const std::vector<std::uint8_t> inside = container_mask(scan, truth, voxel);
  const auto grey = scan.as<std::uint8_t>();
  std::size_t pore = 0, all = 0;
  for (std::size_t i = 0; i < grey.size(); ++i) {
    const auto k = static_cast<std::int64_t>(i) / (scan.dims[0] * scan.dims[1]);
    if (inside[i] == 0 || scan.origin[2] + double(k) * voxel > f.sand_top_z)
      continue;
    ++all;
    pore += grey[i] < 135 ? 1 : 0;  // noise of 6 never crosses 65 grey levels
  }
  const double expected = double(pore) / double(all);
  EXPECT_GT(expected, 0.3);
  EXPECT_LT(expected, 0.6);
  EXPECT_NEAR(f.bulk, expected, 0.005);
  // Windows of 20 voxels: 7 × 7 × 6, the ones deep in the sand near the bulk value, those
  // above the sand or outside the cup empty.
  EXPECT_EQ(f.dims, (Index3{7, 7, 6}));
  EXPECT_NEAR(f.step[0], 2e-3, 1e-12);  // 20 whole voxels
  EXPECT_NEAR(f.step[2], 2e-3, 1e-12);
  const auto window = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    return f.porosity[static_cast<std::size_t>(i + f.dims[0] * (j + f.dims[1] * k))];
  };
  for (std::int64_t k = 1; k <= 2; ++k)
    for (std::int64_t j = 2; j <= 4; ++j)
      for (std::int64_t i = 2; i <= 4; ++i)
        EXPECT_NEAR(window(i, j, k), f.bulk, 0.12) << i << " " << j << " " << k;
  EXPECT_TRUE(std::isnan(window(0, 0, 2)));  // outside the cup
  EXPECT_TRUE(std::isnan(window(3, 3, 5)));  // above the sand
  EXPECT_THROW((void)measure_porosity(scan, {70, 200}, truth, 0), ParameterError);
  EXPECT_THROW((void)measure_porosity(scan, {200, 70}, truth, 2e-3), ParameterError);
}

TEST(Porosity, EveryVoxelLooksUpTheWindowThatHoldsIt) {
  const Container truth = cup();
  const Volume scan = scan_of(truth, 7e-3, 6, 3);
  const PorosityField f = measure_porosity(scan, {70, 200}, truth, 2e-3);
  ASSERT_EQ(f.dims, (Index3{7, 7, 6}));
  // Voxel (x, y, z) lies in window (x, y, z) / 20: its centre must look that window up,
  // including the last, partial windows (136 and 110 are not multiples of 20).
  for (std::int64_t z = 0; z < scan.dims[2]; z += 3)
    for (std::int64_t y = 0; y < scan.dims[1]; y += 5)
      for (std::int64_t x = 0; x < scan.dims[0]; x += 7) {
        const Vec3 centre{scan.origin[0] + double(x) * voxel, scan.origin[1] + double(y) * voxel,
                          scan.origin[2] + double(z) * voxel};
        const float expected =
            f.porosity[static_cast<std::size_t>(x / 20 + 7 * (y / 20 + 7 * (z / 20)))];
        const double got = porosity_at(f, centre);
        if (std::isnan(expected))
          EXPECT_TRUE(std::isnan(got)) << x << " " << y << " " << z;
        else
          EXPECT_EQ(got, double(expected)) << x << " " << y << " " << z;
      }
  // Outside the scan, and in a field never measured: no value.
  EXPECT_TRUE(std::isnan(porosity_at(f, {scan.origin[0] - 2e-3, 0.007, 0.005})));
  EXPECT_TRUE(std::isnan(porosity_at(PorosityField{}, {0, 0, 0})));

  // The profile: per layer, the mean of the windows that have a value.
  const std::vector<PorosityLayer> layers = porosity_by_height(f);
  ASSERT_FALSE(layers.empty());
  double previous_z = -1;
  for (const PorosityLayer& layer : layers) {
    const auto k = static_cast<std::int64_t>(std::lround((layer.z - f.origin[2]) / f.step[2]));
    double sum = 0;
    std::size_t count = 0;
    for (std::int64_t i = 0; i < 49; ++i) {
      const float value = f.porosity[static_cast<std::size_t>(i + 49 * k)];
      if (!std::isnan(value)) {
        sum += value;
        ++count;
      }
    }
    EXPECT_EQ(layer.windows, count);
    EXPECT_NEAR(layer.porosity, sum / double(count), 1e-12);
    EXPECT_GT(layer.z, previous_z);
    previous_z = layer.z;
  }
  // Layer 5 is above the sand: left out.
  EXPECT_LT(layers.back().z, f.origin[2] + 4.5 * f.step[2]);
}

TEST(ContainerDetection, AScanWithoutSandIsRefusedNamingIt) {
  Volume empty = Volume::allocate({40, 40, 40}, {voxel, voxel, voxel}, VoxelType::uint8);
  auto out = empty.as<std::uint8_t>();
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = i % 2 ? 70 : 200;  // two grey levels, but no grain survives the speck filter
  try {
    (void)detect_container(empty, "empty.tif");
    FAIL() << "a container was found in a scan without sand";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("empty.tif"), std::string::npos) << e.what();
  }
}

// The CLI streams the scan (io::open_scan): every pass reads its slices from the file. The
// results must be those of the scan held in memory, to the bit, through every pass: the
// container's detection, the grey peaks, the watershed in blocks (which read slabs that do
// not start at slice 0), the repair and the porosity windows (a layer of windows a slab).
TEST(GrainStage, AStreamedScanGivesWhatTheScanInMemoryGives) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "burrow-streamed-scan-test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Volume scan = scan_of(cup(), 7e-3, 6, 3);
  const fs::path path = dir / "cup.tif";
  io::write_volume(scan, path);
  Volume in_memory = io::read_volume(path);
  const Volume streamed = io::open_scan(path);
  ASSERT_FALSE(streamed.in_memory());
  ASSERT_EQ(streamed.dims, scan.dims);

  Parameters p;
  p.segmentation.block_slices = 40;  // three blocks, two at a time
  p.segmentation.porosity_window_mm = 2;
  const GrainStageOptions options{.build_avatars = false, .detect_container = true};
  const GrainStageResult a = run_grain_stage(in_memory, p, {}, options);
  const GrainStageResult b = run_grain_stage(streamed, p, {}, options);
  fs::remove_all(dir);

  EXPECT_EQ(a.segmentation.blocks, 3u);
  EXPECT_GT(a.segmentation.grains.size(), 100u);
  EXPECT_EQ(a.container, b.container);
  EXPECT_EQ(a.segmentation.peaks.pore, b.segmentation.peaks.pore);
  EXPECT_EQ(a.segmentation.peaks.solid, b.segmentation.peaks.solid);
  EXPECT_EQ(a.segmentation.solid_fraction, b.segmentation.solid_fraction);
  EXPECT_EQ(a.segmentation.labels.voxels, b.segmentation.labels.voxels);
  EXPECT_EQ(a.segmentation.grains.size(), b.segmentation.grains.size());
  EXPECT_EQ(a.porosity.bulk, b.porosity.bulk);
  EXPECT_EQ(a.porosity.dims, b.porosity.dims);
  ASSERT_EQ(a.porosity.porosity.size(), b.porosity.porosity.size());
  EXPECT_EQ(std::memcmp(a.porosity.porosity.data(), b.porosity.porosity.data(),
                        a.porosity.porosity.size() * sizeof(float)),
            0);
  // And the streamed porosity is the measurement the test above checks: the bulk value of
  // the grey levels (not a copy of a wrong one).
  EXPECT_GT(b.porosity.bulk, 0.3);
  EXPECT_LT(b.porosity.bulk, 0.6);
}

}  // namespace
}  // namespace burrow::segment
