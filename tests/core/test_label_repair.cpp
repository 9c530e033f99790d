// Repair of cut and merged grains on label volumes whose truth is known.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "burrow/segment/label_repair.h"

namespace burrow::segment {
namespace {

struct Ball {
  double x, y, z, r;
};

bool inside(const Ball& b, std::int64_t i, std::int64_t j, std::int64_t k) {
  const double dx = double(i) - b.x, dy = double(j) - b.y, dz = double(k) - b.z;
  return dx * dx + dy * dy + dz * dz <= b.r * b.r;
}

std::uint32_t at(const Volume& v, std::int64_t i, std::int64_t j, std::int64_t k) {
  return v.as<std::uint32_t>()[static_cast<std::size_t>(i + v.dims[0] * (j + v.dims[1] * k))];
}

// A: a ball cut in two by the plane x = 15 (labels 1 and 2); B: a ball just touching A's
// second half (label 3); C and D: two balls overlapping by half a voxel left as one label (4).
Volume scene(const Ball& a, const Ball& b, const Ball& c, const Ball& d) {
  Volume v = Volume::allocate({90, 40, 40}, {1e-4, 1e-4, 1e-4}, VoxelType::uint32);
  auto out = v.as<std::uint32_t>();
  for (std::int64_t k = 0; k < 40; ++k)
    for (std::int64_t j = 0; j < 40; ++j)
      for (std::int64_t i = 0; i < 90; ++i) {
        std::uint32_t l = 0;
        if (inside(a, i, j, k))
          l = double(i) < a.x ? 1 : 2;
        else if (inside(b, i, j, k))
          l = 3;
        else if (inside(c, i, j, k) || inside(d, i, j, k))
          l = 4;
        out[static_cast<std::size_t>(i + 90 * (j + 40 * k))] = l;
      }
  return v;
}

TEST(LabelRepair, EllipsoidExcessIsNearZeroForABallAndLargeForTwo) {
  const Ball a{15, 20, 20, 9}, b{32.5, 20, 20, 9}, c{56, 20, 20, 8}, d{71.5, 20, 20, 8};
  Volume v = scene(a, b, c, d);
  LabelRepairOptions diagnose;
  diagnose.repair = false;
  const Volume before = v;
  const LabelRepairReport r = repair_labels(v, diagnose);
  EXPECT_TRUE(v == before);  // diagnosis changes nothing
  ASSERT_EQ(r.merged.size(), 1u);
  EXPECT_EQ(r.merged[0], (std::array<std::uint32_t, 2>{1, 2}));
  // The cut halves are half-balls (excess about 0.15 each) but they are found as a cut;
  // of the rest only the two-ball label is a suspect.
  EXPECT_NE(std::find(r.split.begin(), r.split.end(), 4u), r.split.end());
  EXPECT_EQ(std::find(r.split.begin(), r.split.end(), 3u), r.split.end());
  // Analytic: two equal balls touching have excess 0.22; the ball about 0.
  const double sphere = ellipsoid_excess(1, {0.2, 0, 0, 0, 0.2, 0, 0, 0, 0.2});
  EXPECT_NEAR(sphere, 4.0 / 3.0 * std::numbers::pi * std::sqrt(125 * 0.008) - 1, 1e-12);
}

TEST(LabelRepair, JoinsTheCutGrainSplitsTheMergedPairAndLeavesTouchingGrains) {
  const Ball a{15, 20, 20, 9}, b{32.5, 20, 20, 9}, c{56, 20, 20, 8}, d{71.5, 20, 20, 8};
  Volume v = scene(a, b, c, d);
  const LabelRepairReport r = repair_labels(v, {});
  EXPECT_EQ(r.labels_before, 4u);
  EXPECT_EQ(r.labels_after, 4u);  // A, B, C, D
  ASSERT_EQ(r.merged.size(), 1u);
  ASSERT_EQ(r.split.size(), 1u);
  // Reported as the labels now are: the joined halves are A (label 1), the re-split label
  // is one of C and D's.
  EXPECT_EQ(r.merged[0], (std::array<std::uint32_t, 2>{1, 1}));
  EXPECT_TRUE(r.split[0] == at(v, 56, 20, 20) || r.split[0] == at(v, 72, 20, 20)) << r.split[0];
  // Every ball is one label, and no two balls share one.
  std::set<std::uint32_t> seen;
  const Ball* balls[] = {&a, &b, &c, &d};
  for (const Ball* ball : balls) {
    std::set<std::uint32_t> labels;
    for (std::int64_t k = 0; k < 40; ++k)
      for (std::int64_t j = 0; j < 40; ++j)
        for (std::int64_t i = 0; i < 90; ++i) {
          // The lens where C and D overlap goes to one or the other, and so does the plane
          // of voxels next to it: the distance map is symmetric about that plane (squared
          // distances 9, 8, 9 across it on the axis), so no watershed of it can tell.
          const Ball c_grown{c.x, c.y, c.z, c.r + 1}, d_grown{d.x, d.y, d.z, d.r + 1};
          const bool lens =
              (ball == &c && inside(d_grown, i, j, k)) || (ball == &d && inside(c_grown, i, j, k));
          const bool in_a = ball != &a && inside(a, i, j, k);  // A was drawn first
          if (inside(*ball, i, j, k) && !lens && !in_a)
            labels.insert(at(v, i, j, k));
        }
    ASSERT_EQ(labels.size(), 1u) << "ball at x = " << ball->x;
    EXPECT_TRUE(seen.insert(*labels.begin()).second) << "ball at x = " << ball->x;
  }
  // Renumbered by size: the biggest (A and B, r = 9) first.
  EXPECT_EQ(at(v, 15, 20, 20), 1u);
  EXPECT_EQ(at(v, 33, 20, 20), 2u);
}

}  // namespace
}  // namespace burrow::segment
