#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "burrow/error.h"
#include "burrow/segment/label_statistics.h"

namespace burrow {
namespace {

constexpr double h = 1e-4;  // 0.1 mm voxels
constexpr double density = 2650;

Volume empty_labels(Index3 dims) {
  Volume v = Volume::allocate(dims, {h, h, h}, VoxelType::uint32);
  v.origin = {0, 0, 0};
  return v;
}

void set(Volume& v, std::int64_t i, std::int64_t j, std::int64_t k, std::uint32_t label) {
  v.as<std::uint32_t>()[static_cast<std::size_t>((k * v.dims[1] + j) * v.dims[0] + i)] = label;
}

TEST(LabelStatistics, BoxIsMeasuredExactly) {
  // A 10 × 6 × 4 voxel box: voxel-count volume, mid-point centroid and the solid box's
  // inertia m(b² + c²)/12 are exact for voxel cubes.
  Volume labels = empty_labels({20, 20, 20});
  for (std::int64_t k = 3; k < 7; ++k)
    for (std::int64_t j = 5; j < 11; ++j)
      for (std::int64_t i = 2; i < 12; ++i)
        set(labels, i, j, k, 7);
  const GrainTable t = segment::measure_labels(labels, density);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t.id[0], 7u);
  EXPECT_EQ(t.voxel_count[0], 240);
  EXPECT_NEAR(t.volume[0], 240 * h * h * h, 1e-18);
  EXPECT_NEAR(t.centroid[0][0], 6.5 * h, 1e-12);
  EXPECT_NEAR(t.centroid[0][1], 7.5 * h, 1e-12);
  EXPECT_NEAR(t.centroid[0][2], 4.5 * h, 1e-12);
  const double a = 10 * h, b = 6 * h, c = 4 * h, m = density * a * b * c;
  // Ascending: about x (long axis) is the smallest.
  EXPECT_NEAR(t.principal_inertia[0][0] / (m * (b * b + c * c) / 12), 1.0, 1e-9);
  EXPECT_NEAR(t.principal_inertia[0][1] / (m * (a * a + c * c) / 12), 1.0, 1e-9);
  EXPECT_NEAR(t.principal_inertia[0][2] / (m * (a * a + b * b) / 12), 1.0, 1e-9);
  // The principal axis of the smallest moment is x (up to sign).
  const auto& q = t.orientation[0];
  const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
  EXPECT_NEAR(std::abs((rotation * Eigen::Vector3d::UnitX()).x()), 1.0, 1e-9);
  EXPECT_EQ(t.bounding_box[0], (std::array<std::int64_t, 6>{2, 5, 3, 11, 10, 6}));
  EXPECT_EQ(t.flags[0], 0u);
}

TEST(LabelStatistics, VoxelisedSphereMatchesTheSphereWithinGridError) {
  const double r_vox = 12;
  Volume labels = empty_labels({32, 32, 32});
  const double c = 15.5;  // between voxel centres: symmetric about the centre
  for (std::int64_t k = 0; k < 32; ++k)
    for (std::int64_t j = 0; j < 32; ++j)
      for (std::int64_t i = 0; i < 32; ++i) {
        const double d = std::hypot(i - c, j - c, k - c);
        if (d < r_vox)
          set(labels, i, j, k, 3);
      }
  const GrainTable t = segment::measure_labels(labels, density);
  ASSERT_EQ(t.size(), 1u);
  const double r = r_vox * h;
  const double exact_volume = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  EXPECT_NEAR(t.volume[0] / exact_volume, 1.0, 0.01);
  for (int d = 0; d < 3; ++d)
    EXPECT_NEAR(t.centroid[0][d], c * h, 1e-12);
  const double m = density * exact_volume;
  for (int d = 0; d < 3; ++d)
    EXPECT_NEAR(t.principal_inertia[0][d] / (0.4 * m * r * r), 1.0, 0.02);
  EXPECT_NEAR(t.radius[0], r, 0.5 * h);
  EXPECT_NEAR(t.equivalent_radius[0], r, 0.01 * r);
}

TEST(LabelStatistics, RowsAreInLabelOrderAndCutGrainsFlagged) {
  Volume labels = empty_labels({4, 4, 4});
  set(labels, 0, 0, 3, 9);  // top slice
  set(labels, 1, 1, 0, 2);  // bottom slice
  set(labels, 2, 2, 2, 5);
  const GrainTable t = segment::measure_labels(labels, density);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t.id, (std::vector<std::uint32_t>{2, 5, 9}));
  EXPECT_EQ(t.flags[0], grain_cut_by_bottom);
  EXPECT_EQ(t.flags[1], 0u);
  EXPECT_EQ(t.flags[2], grain_cut_by_top);
}

TEST(LabelStatistics, WrongTypeOrVoxelSizeIsRefused) {
  Volume grey = Volume::allocate({2, 2, 2}, {h, h, h}, VoxelType::uint8);
  EXPECT_THROW((void)segment::measure_labels(grey, density), FileError);
  Volume labels = empty_labels({2, 2, 2});
  labels.spacing[1] = 0;
  EXPECT_THROW((void)segment::measure_labels(labels, density), FileError);
}

}  // namespace
}  // namespace burrow

#include "burrow/segment/grain_shape.h"

namespace burrow {
namespace {

TEST(GrainShape, EllipsoidAxesComeBackFromItsInertia) {
  const double a = 3e-3, b = 2e-3, c = 1e-3, m = 0.02;
  const Vec3 inertia{m * (b * b + c * c) / 5, m * (a * a + c * c) / 5, m * (a * a + b * b) / 5};
  const auto d = segment::shape_descriptors(inertia, m);
  EXPECT_NEAR(d.axes[0], a, 1e-12);
  EXPECT_NEAR(d.axes[1], b, 1e-12);
  EXPECT_NEAR(d.axes[2], c, 1e-12);
  EXPECT_NEAR(d.elongation, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(d.flatness, 0.5, 1e-12);
  // Order of the moments does not matter; a sphere is 1 and 1.
  const auto s = segment::shape_descriptors({0.4 * m * a * a, 0.4 * m * a * a, 0.4 * m * a * a}, m);
  EXPECT_NEAR(s.axes[0], a, 1e-12);
  EXPECT_NEAR(s.elongation, 1.0, 1e-12);
  EXPECT_NEAR(s.flatness, 1.0, 1e-12);
}

}  // namespace
}  // namespace burrow
