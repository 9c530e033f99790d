#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "burrow/analysis/evaluate.h"
#include "burrow/error.h"
#include "burrow/io/volume_io.h"

namespace burrow {
namespace {

namespace fs = std::filesystem;

void fill_box(Volume& v, Index3 lo, Index3 hi, std::uint32_t label) {
  for (auto k = lo[2]; k < hi[2]; ++k)
    for (auto j = lo[1]; j < hi[1]; ++j)
      for (auto i = lo[0]; i < hi[0]; ++i)
        v.as<std::uint32_t>()[static_cast<std::size_t>((k * v.dims[1] + j) * v.dims[0] + i)] =
            label;
}

TEST(EvaluateSegmentation, CountsMatchesSplitsAndMerges) {
  const fs::path dir = fs::temp_directory_path() / ("burrow-eval-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Volume truth = Volume::allocate({40, 10, 10}, {1e-4, 1e-4, 1e-4}, VoxelType::uint32);
  Volume predicted = truth;
  fill_box(truth, {0, 0, 0}, {10, 10, 10}, 1);   // A: found exactly
  fill_box(truth, {10, 0, 0}, {20, 10, 10}, 2);  // B: split 60/40
  fill_box(truth, {20, 0, 0}, {35, 10, 10}, 3);  // C and D: merged, C three times D
  fill_box(truth, {35, 0, 0}, {40, 10, 10}, 4);
  fill_box(predicted, {0, 0, 0}, {10, 10, 10}, 11);
  fill_box(predicted, {10, 0, 0}, {16, 10, 10}, 12);
  fill_box(predicted, {16, 0, 0}, {20, 10, 10}, 13);
  fill_box(predicted, {20, 0, 0}, {40, 10, 10}, 14);
  io::write_volume(truth, dir / "truth.tif");
  io::write_volume(predicted, dir / "predicted.tif");

  const auto same = analysis::evaluate_segmentation(dir / "truth.tif", dir / "truth.tif");
  EXPECT_EQ(same.matched, 4u);
  EXPECT_DOUBLE_EQ(same.f1, 1.0);
  EXPECT_DOUBLE_EQ(same.median_iou, 1.0);
  EXPECT_DOUBLE_EQ(same.split_fraction, 0.0);

  const auto m = analysis::evaluate_segmentation(dir / "predicted.tif", dir / "truth.tif");
  EXPECT_EQ(m.truth_grains, 4u);
  EXPECT_EQ(m.predicted_grains, 4u);
  EXPECT_EQ(m.matched, 3u);  // A (IoU 1), B's larger part (0.6), C (0.75)
  EXPECT_DOUBLE_EQ(m.precision, 0.75);
  EXPECT_DOUBLE_EQ(m.recall, 0.75);
  EXPECT_DOUBLE_EQ(m.f1, 0.75);
  EXPECT_DOUBLE_EQ(m.split_fraction, 0.25);          // B
  EXPECT_DOUBLE_EQ(m.merged_fraction, 0.5);          // C and D
  EXPECT_DOUBLE_EQ(m.median_iou, (0.6 + 0.75) / 2);  // best IoUs 1, 0.6, 0.75, 0.25
  // Centroid errors of the matches: 0, 2 voxels (B: 12.5 vs 14.5), 2.5 (C: 29.5 vs 27).
  EXPECT_DOUBLE_EQ(m.median_centroid_error_voxels, 2.0);
  EXPECT_NEAR(m.median_volume_error, 1.0 / 3.0, 1e-12);  // 0, 0.4, 1/3

  Volume wrong = Volume::allocate({5, 5, 5}, {1e-4, 1e-4, 1e-4}, VoxelType::uint32);
  io::write_volume(wrong, dir / "wrong.tif");
  EXPECT_THROW((void)analysis::evaluate_segmentation(dir / "wrong.tif", dir / "truth.tif"),
               FileError);
  fs::remove_all(dir);
}

synth::ExperimentTruth grid_truth() {
  synth::ExperimentTruth t;
  t.grains.resize(6);
  for (std::size_t r = 0; r < 6; ++r) {
    t.grains.id[r] = static_cast<std::uint32_t>(r + 1);
    t.grains.centroid[r] = {double(r) * 3e-3, 0, 0};
    t.grains.radius[r] = 1.2e-3;
  }
  t.removal_frame = {2, 3, 4, 5, -1, -1};
  return t;
}

TEST(EvaluateRemoval, ClassifiesEveryOutcome) {
  const synth::ExperimentTruth truth = grid_truth();
  GrainTable found;
  found.resize(7);
  Excavation e;
  // Project rows in another order, centroids off by 0.1 mm; one extra grain far away.
  const std::size_t truth_row[7] = {5, 4, 3, 2, 1, 0, 99};
  e.removal_frame = {-1, 7, 5, -1, 4, 2, 3};
  for (std::size_t g = 0; g < 7; ++g) {
    found.centroid[g] =
        truth_row[g] < 6 ? Vec3{double(truth_row[g]) * 3e-3 + 1e-4, 0, 0} : Vec3{1, 1, 1};
  }
  e.moved.assign(7, 0);
  const auto m = analysis::evaluate_removal(found, e, truth);
  EXPECT_EQ(m.matched_grains, 6u);
  EXPECT_EQ(m.truth_removed, 4u);
  EXPECT_DOUBLE_EQ(m.exact_fraction, 0.5);        // truth 2 found 2, truth 5 found 5
  EXPECT_DOUBLE_EQ(m.off_by_one_fraction, 0.25);  // truth 3, found 4
  EXPECT_DOUBLE_EQ(m.missed_fraction, 0.25);      // truth 5, never
  EXPECT_EQ(m.false_removals, 1u);                // truth kept (row 4), found 7
  EXPECT_DOUBLE_EQ(m.false_removal_fraction, 0.5);
}

TEST(EvaluateTunnels, FindsMeasuresAndFlagsInventedTunnels) {
  synth::ExperimentTruth truth;
  synth::TunnelTruth t;
  t.vertices = {
      {0, 0, 0.05},
      {0.02 * std::cos(std::numbers::pi / 6), 0, 0.05 - 0.02 * std::sin(std::numbers::pi / 6)}};
  t.segment_digging_angles = {std::numbers::pi / 6};
  t.radius = 2e-3;
  truth.tunnels = {t};
  Tunnel found;
  for (int k = 0; k <= 10; ++k) {
    const double s = 0.002 * k;
    TunnelSample p;
    p.position = {s * std::cos(std::numbers::pi / 6), 1e-4,
                  0.05 - s * std::sin(std::numbers::pi / 6)};
    p.digging_angle = std::numbers::pi / 6 + 2 * std::numbers::pi / 180;
    p.radius = 2.2e-3;
    p.moment_radius = 2.4e-3;
    p.wall_radius = k % 2 == 0 ? 1.9e-3 : 0;  // 0: no kept grain near, not counted
    found.samples.push_back(p);
  }
  Tunnel elsewhere = found;
  for (auto& p : elsewhere.samples)
    p.position[1] += 0.02;
  const auto m = analysis::evaluate_tunnels({elsewhere, found}, truth, 2.3e-3);
  EXPECT_EQ(m.found, 1u);
  EXPECT_EQ(m.invented, 1u);
  EXPECT_NEAR(m.centreline_rms_mm, 0.1, 1e-9);
  EXPECT_NEAR(m.digging_angle_error_deg, 2.0, 1e-9);
  EXPECT_NEAR(m.radius_error, 0.1, 1e-9);
  EXPECT_NEAR(m.moment_radius_error, 0.2, 1e-9);
  EXPECT_NEAR(m.wall_radius_error, 0.05, 1e-9);
  EXPECT_EQ(m.tube_radius_error, 0);  // no tube radii given
  // Tube radii, one per project tunnel: the found one's is compared (2.2 mm against 2).
  const auto with_tubes =
      analysis::evaluate_tunnels({elsewhere, found}, truth, 2.3e-3, {5e-3, 2.2e-3});
  EXPECT_NEAR(with_tubes.tube_radius_error, 0.1, 1e-9);
}

}  // namespace
}  // namespace burrow
