// The tiny synthetic experiment checked against its own truth and against what sand
// should look like (issue: solid fraction, coordination, no overlap, grey histogram).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "burrow/analysis/evaluate.h"
#include "burrow/error.h"
#include "burrow/io/volume_io.h"
#include "burrow/progress.h"
#include "burrow/segment/segmentation.h"
#include "burrow/synth/experiment.h"
#include "burrow/synth/sphere_packing.h"

namespace burrow {
namespace {

namespace fs = std::filesystem;

class TinyExperiment : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: CTest runs each test of this suite in its own process, in
    // parallel.
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("burrow-tiny-experiment-" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    summary_ = new synth::ExperimentSummary(
        synth::write_experiment(synth::experiment_preset("tiny"), *dir_));
    truth_ = new synth::ExperimentTruth(synth::read_truth(*dir_ / "truth.h5"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete truth_;
    delete summary_;
    delete dir_;
  }
  static fs::path* dir_;
  static synth::ExperimentSummary* summary_;
  static synth::ExperimentTruth* truth_;
};
fs::path* TinyExperiment::dir_ = nullptr;
synth::ExperimentSummary* TinyExperiment::summary_ = nullptr;
synth::ExperimentTruth* TinyExperiment::truth_ = nullptr;

TEST_F(TinyExperiment, PackingLooksLikeSand) {
  EXPECT_EQ(summary_->grains, 300u);
  EXPECT_EQ(truth_->grains.size(), 300u);  // every grain got voxels
  EXPECT_GE(summary_->solid_fraction, 0.55);
  EXPECT_LE(summary_->solid_fraction, 0.64);
  EXPECT_GE(summary_->mean_coordination, 4.0);
  EXPECT_EQ(summary_->overlapping_voxels, 0u);
}

TEST_F(TinyExperiment, GrainsHaveTheSizeAndShapeOfSievedSand) {
  const auto& t = truth_->grains;
  std::vector<double> diameters_mm;
  for (std::size_t r = 0; r < t.size(); ++r) {
    diameters_mm.push_back(2e3 * t.equivalent_radius[r]);
    const Vec3& axes = truth_->semi_axes[r];
    const double elongation = axes[1] / axes[0], flatness = axes[2] / axes[1];
    EXPECT_GE(elongation, 0.69);
    EXPECT_LE(elongation, 0.93);
    EXPECT_GE(flatness, 0.71);
    EXPECT_LE(flatness, 0.96);
    // Measured principal moments are distinct: the grains are not spheres.
    EXPECT_LT(t.principal_inertia[r][0], 0.97 * t.principal_inertia[r][2]);
  }
  std::sort(diameters_mm.begin(), diameters_mm.end());
  const double median = diameters_mm[diameters_mm.size() / 2];
  EXPECT_NEAR(median, 2.3, 0.25);  // about 33 voxels across at 70 µm
  EXPECT_GT(diameters_mm[diameters_mm.size() / 10], 0.75 * median);  // narrow distribution
  EXPECT_LT(diameters_mm[diameters_mm.size() * 9 / 10], 1.25 * median);
}

TEST_F(TinyExperiment, ScansHaveTheRightGeometryAndGreyLevels) {
  const io::VolumeInfo hr = io::probe_volume(*dir_ / "scan-hr.tif");
  EXPECT_EQ(hr.dims, summary_->hr_dims);
  EXPECT_EQ(hr.type, VoxelType::uint16);
  ASSERT_TRUE(hr.spacing.has_value());
  EXPECT_NEAR((*hr.spacing)[0], 7e-5, 1e-12);
  const Volume scan = io::read_volume(*dir_ / "scan-hr.tif");
  // Histogram inside the sand: two peaks, pore and solid; after spam's normalisation
  // (pore peak → 64, solid peak → 191) they sit either side of 128.
  std::vector<std::int64_t> histogram(65536 / 256, 0);
  const auto values = scan.as<std::uint16_t>();
  const Container& c = truth_->container;
  const auto [nx, ny, nz] = scan.dims;
  for (std::int64_t k = 0; k < nz; ++k) {
    const double z = scan.origin[2] + double(k) * scan.spacing[2] - c.axis_center[2];
    if (z < 0.1 * truth_->fill_height || z > 0.9 * truth_->fill_height)
      continue;
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i) {
        const double x = scan.origin[0] + double(i) * scan.spacing[0] - c.axis_center[0];
        const double y = scan.origin[1] + double(j) * scan.spacing[1] - c.axis_center[1];
        if (std::hypot(x, y) > 0.8 * synth::frustum_radius(c, z))
          continue;
        ++histogram[values[static_cast<std::size_t>((k * ny + j) * nx + i)] / 256];
      }
  }
  const auto peak_in = [&](std::size_t lo, std::size_t hi) {
    return static_cast<double>(
               std::max_element(histogram.begin() + static_cast<std::ptrdiff_t>(lo),
                                histogram.begin() + static_cast<std::ptrdiff_t>(hi)) -
               histogram.begin()) *
               256 +
           128;
  };
  const double pore = peak_in(0, 96), solid = peak_in(96, 256);
  EXPECT_NEAR(pore, 12000, 1500);
  EXPECT_NEAR(solid, 36000, 1500);
  const auto normalise = [&](double v) { return 64 + (v - pore) * (191 - 64) / (solid - pore); };
  EXPECT_LT(normalise(pore), 128);
  EXPECT_GT(normalise(solid), 128);
  EXPECT_NEAR(normalise((12000 + 36000) / 2.0), 127.5, 6);
  // Noise: the spread around the solid peak is well above zero (denoising worthwhile).
  std::int64_t near_solid = 0, total = 0;
  for (std::size_t b = 96; b < 256; ++b) {
    total += histogram[b];
    if (std::abs(double(b * 256 + 128) - solid) < 512)
      near_solid += histogram[b];
  }
  EXPECT_LT(double(near_solid) / double(total), 0.6);

  for (int f : truth_->frame_indices) {
    char name[32];
    std::snprintf(name, sizeof name, "frame-%03d.tif", f);
    const io::VolumeInfo lr = io::probe_volume(*dir_ / "frames" / name);
    EXPECT_EQ(lr.dims, summary_->lr_dims);
    EXPECT_NEAR((*lr.spacing)[0], 1.4e-4, 1e-12);
  }
}

TEST_F(TinyExperiment, TruthIsConsistent) {
  const auto& t = *truth_;
  EXPECT_EQ(t.frame_indices, (std::vector<std::int32_t>{1, 2, 3, 4}));
  ASSERT_EQ(t.frame_to_reference.size(), 4u);
  ASSERT_EQ(t.tunnels.size(), 1u);
  const synth::TunnelTruth& tunnel = t.tunnels[0];
  EXPECT_NEAR(tunnel.vertices.front()[2] - t.container.axis_center[2], t.fill_height,
              1e-12);  // starts at the surface
  for (double angle : tunnel.segment_digging_angles) {
    EXPECT_GE(angle * 180 / M_PI, 29.9);
    EXPECT_LE(angle * 180 / M_PI, 45.1);
  }
  // Removed grains are those within the tunnel radius of its centreline, and a grain
  // removed at frame f is near the part dug by f.
  std::size_t removed = 0;
  for (std::size_t r = 0; r < t.grains.size(); ++r) {
    const int f = t.removal_frame[r];
    if (f < 0)
      continue;
    ++removed;
    EXPECT_GE(f, 1);
    EXPECT_LE(f, 4);
  }
  EXPECT_EQ(removed, summary_->removed_grains);
  EXPECT_GT(removed, 5u);
  // Frame misalignments are small rigid motions.
  for (const auto& m : t.frame_to_reference) {
    const double angle = 2 * std::acos(std::min(1.0, std::abs(m.rotation[0])));
    EXPECT_LE(angle * 180 / M_PI, 0.51);
  }
}

TEST_F(TinyExperiment, GrainsDisappearFromTheFramesWhenRemoved) {
  // In the last frame, the mean grey over a removed grain's (frame-mapped) centre is pore,
  // over a kept grain's it is solid.
  const auto& t = *truth_;
  const Volume frame = io::read_volume(*dir_ / "frames" / "frame-004.tif");
  const auto values = frame.as<std::uint16_t>();
  const auto& m = t.frame_to_reference.back();
  const double w = m.rotation[0], x = m.rotation[1], y = m.rotation[2], z = m.rotation[3];
  // Rᵀ (p − t): reference → frame coordinates.
  const double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                       2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                       2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
  int removed_dark = 0, removed = 0, kept_bright = 0, kept = 0;
  for (std::size_t r = 0; r < t.grains.size(); ++r) {
    const Vec3& c = t.grains.centroid[r];
    const double px = c[0] - m.translation[0], py = c[1] - m.translation[1],
                 pz = c[2] - m.translation[2];
    const double q[3] = {R[0] * px + R[3] * py + R[6] * pz, R[1] * px + R[4] * py + R[7] * pz,
                         R[2] * px + R[5] * py + R[8] * pz};
    std::int64_t ijk[3];
    for (int d = 0; d < 3; ++d)
      ijk[d] = std::lround((q[d] - frame.origin[d]) / frame.spacing[d]);
    const double v = values[static_cast<std::size_t>(
        (ijk[2] * frame.dims[1] + ijk[1]) * frame.dims[0] + ijk[0])];
    if (t.removal_frame[r] >= 1 && t.removal_frame[r] <= 4) {
      ++removed;
      removed_dark += v < 24000 * 0.92 ? 1 : 0;
    } else {
      ++kept;
      kept_bright += v > 24000 * 1.08 ? 1 : 0;
    }
  }
  EXPECT_GE(removed_dark, removed * 9 / 10) << removed;
  EXPECT_GE(kept_bright, kept * 9 / 10) << kept;
}

// Issue 4's accuracy targets on the tiny sample: the watershed pipeline against the truth.
TEST_F(TinyExperiment, SegmentationRecoversTheGrains) {
  const Volume scan = io::read_volume(*dir_ / "scan-hr.tif");
  const segment::SegmentationResult result =
      segment::segment_scan(scan, Parameters{}, truth_->container);
  EXPECT_NEAR(result.peaks.pore, 12000, 1000);
  EXPECT_NEAR(result.peaks.solid, 36000, 1000);
  const fs::path labels = *dir_ / "labels.tif";
  io::write_volume(result.labels, labels);
  const auto m = analysis::evaluate_segmentation(labels, *dir_ / "truth.h5");
  EXPECT_GE(m.f1, 0.99);
  EXPECT_GE(m.median_iou, 0.90);
  EXPECT_LE(m.split_fraction, 0.01);
  EXPECT_LE(m.merged_fraction, 0.01);
  EXPECT_LE(m.median_centroid_error_voxels, 0.5);
  EXPECT_LE(m.median_volume_error, 0.03);
  EXPECT_EQ(result.grains.size(), m.predicted_grains);
}

// Issue 4: the watershed in slabs of z slices gives the labels of the whole-volume watershed,
// voxel for voxel and number for number, whatever the slab size.
TEST_F(TinyExperiment, SegmentationDoesNotDependOnTheBlockSize) {
  // The middle 120 × 120 columns of the scan, all its height: a scan cropped to the sand,
  // small enough for a few slabs to run in seconds.
  const Volume full = io::read_volume(*dir_ / "scan-hr.tif");
  ASSERT_EQ(full.type, VoxelType::uint16);
  constexpr std::int64_t side = 120;
  Volume scan = Volume::allocate({side, side, full.dims[2]}, full.spacing, VoxelType::uint16);
  const std::int64_t i0 = (full.dims[0] - side) / 2, j0 = (full.dims[1] - side) / 2;
  scan.origin = {full.origin[0] + double(i0) * full.spacing[0],
                 full.origin[1] + double(j0) * full.spacing[1], full.origin[2]};
  const auto from = full.as<std::uint16_t>();
  auto to = scan.as<std::uint16_t>();
  for (std::int64_t k = 0, q = 0; k < scan.dims[2]; ++k)
    for (std::int64_t j = 0; j < side; ++j)
      for (std::int64_t i = 0; i < side; ++i, ++q)
        to[static_cast<std::size_t>(q)] =
            from[static_cast<std::size_t>((k * full.dims[1] + j0 + j) * full.dims[0] + i0 + i)];
  const segment::SegmentationResult whole = segment::segment_scan(scan, Parameters{});
  ASSERT_GT(whole.grains.size(), 50u);
  ASSERT_EQ(whole.blocks, 1u);
  const auto expected = whole.labels.as<std::uint32_t>();
  const auto slab_voxels = static_cast<double>(scan.dims[0] * scan.dims[1]);
  Parameters by_slices;
  by_slices.segmentation.block_slices = 57;
  Parameters by_memory;  // 244 slices of working memory: 100 owned + 2 × 72 of overlap
  by_memory.segmentation.block_memory_gb = 10 * slab_voxels * 244.5 / 1e9;
  for (const Parameters& p : {by_slices, by_memory}) {
    const segment::SegmentationResult blocks = segment::segment_scan(scan, p);
    EXPECT_EQ(blocks.blocks,
              p.segmentation.block_slices == 57 ? 6u : 4u);  // 312 = 5 × 57 + 27 = 3 × 100 + 12
    EXPECT_EQ(blocks.block_conflict_voxels, 0u);
    EXPECT_EQ(blocks.markers, whole.markers);
    EXPECT_EQ(blocks.specks_removed, whole.specks_removed);
    ASSERT_EQ(blocks.grains.size(), whole.grains.size());
    const auto got = blocks.labels.as<std::uint32_t>();
    std::size_t differ = 0;
    for (std::size_t i = 0; i < got.size(); ++i)
      differ += got[i] != expected[i] ? 1 : 0;
    EXPECT_EQ(differ, 0u) << "of " << got.size() << " voxels";
    EXPECT_DOUBLE_EQ(blocks.solid_fraction, whole.solid_fraction);
  }
  // An overlap lower than a grain's height: the blocks read further and run again, and the
  // labels are still those of the whole volume.
  Parameters thin;
  thin.segmentation.block_slices = 150;
  thin.segmentation.block_overlap_voxels = 3;
  const segment::SegmentationResult regrown = segment::segment_scan(scan, thin);
  EXPECT_GT(regrown.block_reruns, 0u);
  const auto got = regrown.labels.as<std::uint32_t>();
  EXPECT_TRUE(std::equal(got.begin(), got.end(), expected.begin()));
}

// A label as tall as the scan (a wall left in) would make a memory-bounded slab read it
// all: refused, naming the label's slices and the parameter, before memory runs out.
TEST(Segmentation, ALabelTooTallForTheBlockMemoryIsRefused) {
  Volume scan = Volume::allocate({40, 40, 200}, {7e-5, 7e-5, 7e-5}, VoxelType::uint16);
  auto values = scan.as<std::uint16_t>();
  for (std::int64_t k = 0, q = 0; k < 200; ++k)
    for (std::int64_t j = 0; j < 40; ++j)
      for (std::int64_t i = 0; i < 40; ++i, ++q)
        values[static_cast<std::size_t>(q)] =
            i >= 16 && i < 24 && j >= 16 && j < 24 ? 36000 : 12000;
  Parameters p;
  p.segmentation.block_overlap_voxels = 8;
  p.segmentation.block_memory_gb = 10 * 1600 * 60.5 / 1e9;  // 60 slices: 44 owned
  p.segmentation.parallel_blocks = 1;
  try {
    (void)segment::segment_scan(scan, p);
    ADD_FAILURE() << "a 200-slice label was segmented in 60-slice blocks";
  } catch (const ParameterError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("a label spanning slices 0-"), std::string::npos) << message;
    EXPECT_NE(message.find("block_memory_gb"), std::string::npos) << message;
  }
  // Given the whole scan's memory, the column is one label.
  p.segmentation.block_memory_gb = 1;
  EXPECT_EQ(segment::segment_scan(scan, p).grains.size(), 1u);
}

TEST(Segmentation, BadScansAreRefusedWithAReason) {
  const Vec3 h{7e-5, 7e-5, 7e-5};
  auto message = [](const Volume& v) {
    try {
      (void)segment::segment_scan(v, Parameters{});
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Volume empty = Volume::allocate({16, 16, 16}, h, VoxelType::uint16);
  EXPECT_NE(message(empty).find("single grey value"), std::string::npos);
  Volume all_solid = empty;
  for (auto& v : all_solid.as<std::uint16_t>())
    v = 36000;
  EXPECT_NE(message(all_solid).find("single grey value"), std::string::npos);
  Volume nan_filled = Volume::allocate({8, 8, 8}, h, VoxelType::float32);
  for (auto& v : nan_filled.as<float>())
    v = std::nanf("");
  EXPECT_NE(message(nan_filled).find("NaN"), std::string::npos);
  Volume no_size = empty;
  no_size.spacing = {0, 0, 0};
  EXPECT_NE(message(no_size).find("voxel size 0"), std::string::npos);
  // Pores with noise, no grains: one histogram peak.
  Volume noise = Volume::allocate({32, 32, 32}, h, VoxelType::uint16);
  std::uint32_t state = 1;
  for (auto& v : noise.as<std::uint16_t>()) {
    int sum = 0;
    for (int k = 0; k < 4; ++k) {
      state = state * 1664525u + 1013904223u;
      sum += static_cast<int>(state >> 24);
    }
    v = static_cast<std::uint16_t>(12000 + 4 * sum);
  }
  EXPECT_NE(message(noise).find("one peak"), std::string::npos);
  // One grain: a bright ball in pore grey is segmented as one grain.
  Volume one = empty;
  auto values = one.as<std::uint16_t>();
  for (std::int64_t k = 0; k < 16; ++k)
    for (std::int64_t j = 0; j < 16; ++j)
      for (std::int64_t i = 0; i < 16; ++i)
        values[static_cast<std::size_t>((k * 16 + j) * 16 + i)] =
            std::hypot(i - 7.5, j - 7.5, k - 7.5) < 5 ? 36000 : 12000;
  Parameters p;
  p.segmentation.min_grain_voxels = 10;
  const auto result = segment::segment_scan(one, p);
  EXPECT_EQ(result.grains.size(), 1u);
  EXPECT_NEAR(result.grains.centroid[0][0], 7.5 * 7e-5, 1e-9);
}

TEST(Experiment, DeterministicForASeedAndDifferentAcrossSeeds) {
  auto options = synth::experiment_preset("tiny");
  options.grains = 40;
  options.frames = 1;
  const std::string pid = std::to_string(::getpid());
  const fs::path a = fs::temp_directory_path() / ("burrow-exp-a-" + pid),
                 b = fs::temp_directory_path() / ("burrow-exp-b-" + pid),
                 c = fs::temp_directory_path() / ("burrow-exp-c-" + pid);
  for (const auto& d : {a, b, c})
    fs::remove_all(d);
  synth::write_experiment(options, a);
  synth::write_experiment(options, b);
  options.seed = 2;
  synth::write_experiment(options, c);
  const Volume va = io::read_volume(a / "frames" / "frame-001.tif");
  EXPECT_EQ(va.voxels, io::read_volume(b / "frames" / "frame-001.tif").voxels);
  EXPECT_EQ(io::read_volume(a / "scan-hr.tif").voxels, io::read_volume(b / "scan-hr.tif").voxels);
  EXPECT_NE(io::read_volume(a / "scan-hr.tif").voxels, io::read_volume(c / "scan-hr.tif").voxels);
  EXPECT_EQ(synth::read_truth(a / "truth.h5").grains, synth::read_truth(b / "truth.h5").grains);
  for (const auto& d : {a, b, c})
    fs::remove_all(d);
}

// Distance (m) from x to a tunnel's centreline.
double distance_to_centreline(const synth::TunnelTruth& t, const Vec3& x) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < t.vertices.size(); ++k) {
    const Vec3& a = t.vertices[k - 1];
    const Vec3& b = t.vertices[k];
    double ab2 = 0, axab = 0;
    for (int i = 0; i < 3; ++i) {
      ab2 += (b[i] - a[i]) * (b[i] - a[i]);
      axab += (x[i] - a[i]) * (b[i] - a[i]);
    }
    const double s = std::clamp(axab / ab2, 0.0, 1.0);
    best =
        std::min(best, std::hypot(x[0] - a[0] - s * (b[0] - a[0]), x[1] - a[1] - s * (b[1] - a[1]),
                                  x[2] - a[2] - s * (b[2] - a[2])));
  }
  return best;
}

TEST(Experiment, TunnelsMayCrossButDoNotRunInsideOneAnother) {
  // Three tunnels in the small container: wall-following tunnels drawn at nearby angles
  // with the same sense used to coincide along most of their length, one excavation in the
  // removals that no detection can split. Each tunnel may share at most 40 % of its length
  // with the earlier ones (centrelines closer than the two radii).
  auto options = synth::experiment_preset("tiny");
  options.tunnels_min = options.tunnels_max = 3;
  options.hr_voxel_mm = options.lr_voxel_mm = 0.5;  // the tunnels do not depend on voxels
  const fs::path dir =
      fs::temp_directory_path() / ("burrow-exp-tunnels-" + std::to_string(::getpid()));
  std::size_t tunnels = 0;
  for (const std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
    options.seed = seed;
    fs::remove_all(dir);
    synth::write_experiment(options, dir);
    const synth::ExperimentTruth truth = synth::read_truth(dir / "truth.h5");
    tunnels += truth.tunnels.size();
    for (std::size_t t = 1; t < truth.tunnels.size(); ++t) {
      const synth::TunnelTruth& tunnel = truth.tunnels[t];
      std::size_t samples = 0, shared = 0;
      for (std::size_t k = 1; k < tunnel.vertices.size(); ++k) {
        const Vec3& a = tunnel.vertices[k - 1];
        const Vec3& b = tunnel.vertices[k];
        // Every 0.1 mm along the tunnel.
        const int steps =
            1 + static_cast<int>(std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]) / 1e-4);
        for (int i = 0; i < steps; ++i, ++samples) {
          const double f = (i + 0.5) / steps;
          const Vec3 x{a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]),
                       a[2] + f * (b[2] - a[2])};
          bool inside = false;
          for (std::size_t e = 0; e < t; ++e)
            inside = inside || distance_to_centreline(truth.tunnels[e], x) <
                                   truth.tunnels[e].radius + tunnel.radius;
          shared += inside ? 1 : 0;
        }
      }
      EXPECT_LE(double(shared) / double(samples), 0.42) << "seed " << seed << " tunnel " << t;
    }
  }
  fs::remove_all(dir);
  EXPECT_GE(tunnels, 12u);  // redrawn, not dropped: most seeds keep their three
}

/// Cancels the operation when a step whose name starts with `at` begins.
struct CancelAt : ProgressSink {
  std::string at;
  CancelToken token;
  explicit CancelAt(std::string step) : at(std::move(step)) {}
  void on_progress(const ProgressEvent& e) override {
    if (e.step.rfind(at, 0) == 0)
      token.request();
  }
};

// An experiment's folder is replaced whole or not at all: a cancel part-way leaves the
// previous experiment as it was (never a scan of one seed beside the truth of another), a
// run of fewer frames leaves none of the old ones, and a folder holding the user's own
// files is refused rather than replaced.
TEST(Experiment, TheFolderIsReplacedWholeOrNotAtAll) {
  auto options = synth::experiment_preset("tiny");
  options.hr_voxel_mm = options.lr_voxel_mm = 0.5;  // fast: the files, not the voxels
  const fs::path parent =
      fs::temp_directory_path() / ("burrow-exp-atomic-" + std::to_string(::getpid()));
  fs::remove_all(parent);
  const fs::path dir = parent / "exp";
  options.seed = 1;
  synth::write_experiment(options, dir);
  const auto frames_in = [&] {
    return std::distance(fs::directory_iterator(dir / "frames"), fs::directory_iterator());
  };
  const auto seed_of = [&] {
    return nlohmann::json::parse(synth::read_truth(dir / "truth.h5").generator_json)["seed"]
        .get<std::uint64_t>();
  };
  ASSERT_EQ(frames_in(), 4);

  options.seed = 2;
  CancelAt cancel("frame 2");
  EXPECT_THROW(synth::write_experiment(options, dir, Progress(&cancel, cancel.token)), Cancelled);
  EXPECT_EQ(seed_of(), 1u);
  EXPECT_EQ(frames_in(), 4);
  EXPECT_EQ(std::distance(fs::directory_iterator(parent), fs::directory_iterator()), 1)
      << "a temporary was left beside the folder";

  options.seed = 3;
  options.frames = 2;
  synth::write_experiment(options, dir);
  EXPECT_EQ(seed_of(), 3u);
  EXPECT_EQ(frames_in(), 2);
  EXPECT_EQ(std::distance(fs::directory_iterator(parent), fs::directory_iterator()), 1);

  std::ofstream(dir / "my-notes.txt") << "mine";
  options.seed = 4;
  try {
    synth::write_experiment(options, dir);
    ADD_FAILURE() << "a folder with the user's files was replaced";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("my-notes.txt"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(dir / "my-notes.txt"));
  EXPECT_EQ(seed_of(), 3u);
  fs::remove_all(parent);
}

TEST(Experiment, BadOptionsAndPresetsAreRefused) {
  EXPECT_THROW((void)synth::experiment_preset("huge"), ParameterError);
  auto options = synth::experiment_preset("tiny");
  options.hr_voxel_mm = 0;
  EXPECT_THROW(synth::write_experiment(options, fs::temp_directory_path() / "never"),
               ParameterError);
  options = synth::experiment_preset("tiny");
  options.packing_fraction = std::nan("");
  EXPECT_THROW(synth::write_experiment(options, fs::temp_directory_path() / "never"),
               ParameterError);
  EXPECT_THROW((void)synth::read_truth(fs::temp_directory_path() / "no-such-truth.h5"), FileError);
}

TEST(SpherePacking, SpheresDoNotOverlapAndStayInTheContainer) {
  Container c{{0, 0, 0}, 5e-3, 6e-3, 12e-3};
  std::vector<double> radii(120, 1e-3);
  const auto p = synth::pack_spheres(c, 10e-3, radii, 3);
  ASSERT_EQ(p.centers.size(), 120u);
  EXPECT_LT(p.max_overlap, 2e-3);
  for (std::size_t i = 0; i < p.centers.size(); ++i) {
    const auto& x = p.centers[i];
    EXPECT_GE(x[2], p.radii[i] * (1 - 2e-3));
    EXPECT_LE(x[2], 10e-3 - p.radii[i] * (1 - 2e-3));
    EXPECT_LE(std::hypot(x[0], x[1]), synth::frustum_radius(c, x[2]));
    for (std::size_t j = i + 1; j < p.centers.size(); ++j) {
      const auto& y = p.centers[j];
      EXPECT_GE(std::hypot(x[0] - y[0], x[1] - y[1], x[2] - y[2]),
                (p.radii[i] + p.radii[j]) * (1 - 4e-3));
    }
  }
  EXPECT_GT(p.solid_fraction, 0.45);
}

}  // namespace
}  // namespace burrow
