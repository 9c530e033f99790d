// The core's own marker watershed (segment/marker_watershed.h): its distance map against a
// brute-force one, its markers against the h-maxima's known answer on two overlapping
// balls, and its labels against ITK's filters and against the balls of a packing.

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include "itk_marker_watershed.h"
#include "segment/marker_watershed.h"

namespace burrow::segment::detail {
namespace {

struct Ball {
  double x, y, z, r;
};

// 1 inside any ball (voxel centres at integer coordinates), 0 elsewhere.
std::vector<std::uint8_t> render(const std::vector<Ball>& balls, Index3 dims) {
  std::vector<std::uint8_t> solid(static_cast<std::size_t>(dims[0] * dims[1] * dims[2]), 0);
  std::size_t q = 0;
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i, ++q)
        for (const Ball& b : balls)
          if (std::hypot(double(i) - b.x, double(j) - b.y, double(k) - b.z) <= b.r)
            solid[q] = 1;
  return solid;
}

void run(Watershed& w, const std::vector<std::uint8_t>& solid, Index3 dims, double h = 1.5,
         std::size_t min_markers = 0) {
  const auto mask = w.solid_mask(dims);
  std::copy(solid.begin(), solid.end(), mask.begin());
  marker_watershed(w, h, {}, min_markers);
}

// Random touching balls of radius 6–9 voxels in a 64³ box, none closer than 0.9 of the sum
// of radii to another: a packing whose grains the watershed should find one for one.
std::vector<Ball> packing(unsigned seed, Index3 dims) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Ball> balls;
  for (int attempt = 0; attempt < 4000 && balls.size() < 60; ++attempt) {
    const double r = 6 + 3 * unit(random);
    const Ball b{r + unit(random) * (double(dims[0]) - 2 * r),
                 r + unit(random) * (double(dims[1]) - 2 * r),
                 r + unit(random) * (double(dims[2]) - 2 * r), r};
    const bool fits = std::all_of(balls.begin(), balls.end(), [&](const Ball& o) {
      return std::hypot(b.x - o.x, b.y - o.y, b.z - o.z) >= 0.9 * (b.r + o.r);
    });
    if (fits)
      balls.push_back(b);
  }
  return balls;
}

TEST(MarkerWatershed, TheDistanceMapIsTheExactSquaredEuclideanDistance) {
  const Index3 dims{23, 17, 19};
  std::mt19937 random(7);
  std::bernoulli_distribution solid_voxel(0.93);
  std::vector<std::uint8_t> solid(23 * 17 * 19);
  for (auto& s : solid)
    s = solid_voxel(random) ? 1 : 0;
  // A plane of solid across the volume and a row without pore: distances along every axis.
  for (std::int64_t j = 0; j < 17; ++j)
    for (std::int64_t i = 0; i < 23; ++i)
      solid[static_cast<std::size_t>((9 * 17 + j) * 23 + i)] = 1;
  Watershed w;
  run(w, solid, dims);
  std::size_t wrong = 0, q = 0;
  for (std::int64_t k = 0; k < 19; ++k)
    for (std::int64_t j = 0; j < 17; ++j)
      for (std::int64_t i = 0; i < 23; ++i, ++q) {
        std::int64_t best = solid[q] == 0 ? 0 : 65535;
        std::size_t p = 0;
        for (std::int64_t c = 0; c < 19; ++c)
          for (std::int64_t b = 0; b < 17; ++b)
            for (std::int64_t a = 0; a < 23; ++a, ++p)
              if (solid[p] == 0)
                best = std::min(best, (a - i) * (a - i) + (b - j) * (b - j) + (c - k) * (c - k));
        wrong += w.squared_distance[q] != best ? 1 : 0;
      }
  EXPECT_EQ(wrong, 0u);
}

// Outside the volume counts as solid, so that a slab's cut faces are not pore; beyond
// 255.998 voxels the squared distance stays at 65,535.
TEST(MarkerWatershed, TheDistanceRunsOnPastTheVolumeAndIsCapped) {
  const Index3 dims{3, 3, 300};
  std::vector<std::uint8_t> solid(9 * 300, 1);
  solid[4] = 0;  // the centre of the first slice
  Watershed w;
  run(w, solid, dims);
  for (std::int64_t k : {1, 100, 255, 256, 299}) {
    const std::int64_t expected = std::min<std::int64_t>(k * k, 65535);
    EXPECT_EQ(w.squared_distance[static_cast<std::size_t>(k * 9 + 4)], expected) << k;
    EXPECT_EQ(w.squared_distance[static_cast<std::size_t>(k * 9)],
              std::min<std::int64_t>(k * k + 2, 65535))
        << k;
  }
}

// Two balls of radius 10 whose neck has a distance of √(r² − (D/2)²): one marker when the
// smaller summit rises less than h above the neck, two when more.
TEST(MarkerWatershed, TwoOverlappingBallsAreOneGrainOrTwoAsTheirNeckAndHSay) {
  const Index3 dims{56, 28, 28};
  const auto balls = [](double d) {
    return std::vector<Ball>{{28 - d / 2, 13.5, 13.5, 10}, {28 + d / 2, 13.5, 13.5, 10}};
  };
  Watershed w;
  run(w, render(balls(2 * std::sqrt(100 - 9.5 * 9.5)), dims), dims);  // neck 9.5: a rise of 0.5
  EXPECT_EQ(w.markers, 1u);
  run(w, render(balls(16), dims), dims);  // neck 6: a rise of 4
  ASSERT_EQ(w.markers, 2u);
  // The flood splits them at the neck: the two halves, mirror images, within a slice.
  std::map<std::uint32_t, std::int64_t> voxels;
  std::size_t unlabelled = 0, q = 0;
  const auto solid = render(balls(16), dims);
  for (std::int64_t k = 0; k < 28; ++k)
    for (std::int64_t j = 0; j < 28; ++j)
      for (std::int64_t i = 0; i < 56; ++i, ++q) {
        if (solid[q] == 0) {
          EXPECT_EQ(w.labels[q], 0u);
          continue;
        }
        unlabelled += w.labels[q] == 0 ? 1 : 0;
        voxels[w.labels[q]] += 1;
        if (i < 26) {
          EXPECT_EQ(w.labels[q], 1u);
        } else if (i > 29) {
          EXPECT_EQ(w.labels[q], 2u);
        }
      }
  EXPECT_EQ(unlabelled, 0u);
  EXPECT_LE(std::abs(voxels[1] - voxels[2]), 28 * 28);
  // Asked for at least three markers, it stops before the flood.
  run(w, solid, dims, 1.5, 3);
  EXPECT_EQ(w.markers, 2u);
  EXPECT_TRUE(w.labels.empty());
}

// The voxels of label a (of one image) shared with label b (of another), and the share of
// the labelled voxels that lie in the label of the other image they share most with.
struct Overlaps {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::int64_t> count;
  [[nodiscard]] double agreement() const {
    std::map<std::uint32_t, std::int64_t> best;
    std::int64_t total = 0, agreeing = 0;
    for (const auto& [key, n] : count)
      best[key.first] = std::max(best[key.first], n), total += n;
    for (const auto& [label, n] : best)
      agreeing += n;
    return double(agreeing) / double(total);
  }
};

// Every ball of a random packing is one label, and the labels are ITK's (Maurer's distance,
// ITK's h-maxima and Beare's watershed) up to the voxels where the two floods tie.
TEST(MarkerWatershed, FindsEveryBallOfAPackingAsItsOwnLabelAsITKDoes) {
  const Index3 dims{64, 64, 64};
  for (unsigned seed : {1u, 2u, 3u}) {
    const std::vector<Ball> balls = packing(seed, dims);
    ASSERT_GE(balls.size(), 25u);
    const std::vector<std::uint8_t> solid = render(balls, dims);
    Watershed w;
    run(w, solid, dims);
    const test::ItkWatershed itk = test::itk_marker_watershed(solid, dims, 1.5);
    EXPECT_EQ(w.markers, balls.size()) << seed;
    EXPECT_EQ(itk.markers, balls.size()) << seed;
    // The ball of a voxel: the one whose centre is nearest in units of its radius.
    Overlaps ours_and_balls, ours_and_itk;
    std::size_t q = 0;
    for (std::int64_t k = 0; k < 64; ++k)
      for (std::int64_t j = 0; j < 64; ++j)
        for (std::int64_t i = 0; i < 64; ++i, ++q) {
          if (solid[q] == 0)
            continue;
          std::uint32_t nearest = 0;
          double best = 1e300;
          for (std::size_t b = 0; b < balls.size(); ++b) {
            const double d =
                std::hypot(double(i) - balls[b].x, double(j) - balls[b].y, double(k) - balls[b].z) /
                balls[b].r;
            if (d < best)
              best = d, nearest = static_cast<std::uint32_t>(b);
          }
          ours_and_balls.count[{w.labels[q], nearest}] += 1;
          ours_and_itk.count[{w.labels[q], itk.labels[q]}] += 1;
        }
    // One label a ball: each label is mostly one ball, each ball mostly one label.
    Overlaps balls_and_ours;
    for (const auto& [key, n] : ours_and_balls.count)
      balls_and_ours.count[{key.second, key.first}] = n;
    EXPECT_GE(ours_and_balls.agreement(), 0.99) << seed;
    EXPECT_GE(balls_and_ours.agreement(), 0.99) << seed;
    EXPECT_GE(ours_and_itk.agreement(), 0.99) << seed;
  }
}

TEST(MarkerWatershed, TheLabelsDoNotDependOnTheThreads) {
  const Index3 dims{64, 64, 64};
  const std::vector<std::uint8_t> solid = render(packing(4, dims), dims);
  Watershed one, two;
  {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    run(one, solid, dims);
  }
  {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
    run(two, solid, dims);
  }
  EXPECT_EQ(one.squared_distance, two.squared_distance);
  EXPECT_EQ(one.labels, two.labels);
  // And the buffers kept from a larger run give the same result.
  Watershed reused;
  run(reused, render(packing(5, {80, 80, 80}), {80, 80, 80}), {80, 80, 80});
  run(reused, solid, dims);
  EXPECT_EQ(reused.labels, one.labels);
}

}  // namespace
}  // namespace burrow::segment::detail
