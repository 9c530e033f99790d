// The centrelines of a tunnel's tree of cluster centres (burrow/tunnel/centrelines.h), on
// trees whose tunnels are known: two that cross, and a branch off a straight tunnel.

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "burrow/tunnel/centrelines.h"

namespace burrow::tunnel {
namespace {

constexpr double pi = std::numbers::pi;

struct Line {
  Eigen::Vector3d through;    // a point of it
  Eigen::Vector3d direction;  // unit, downwards
  double from, to;            // arc length (m) of its ends from `through`
};

Eigen::Vector3d unit_down(double digging_angle_deg, double heading_deg) {
  const double a = digging_angle_deg * pi / 180, h = heading_deg * pi / 180;
  return {std::cos(a) * std::cos(h), std::cos(a) * std::sin(h), -std::sin(a)};
}

// Cluster centres about `step` apart along each line, jittered by up to 0.4 mm.
std::vector<Vec3> centres_along(const std::vector<Line>& lines, double step, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.0004, 0.0004);
  std::vector<Vec3> out;
  for (const Line& l : lines)
    for (double s = l.from; s <= l.to + 1e-12; s += step) {
      const Eigen::Vector3d x = l.through + s * l.direction;
      out.push_back({x[0] + jitter(rng), x[1] + jitter(rng), x[2] + jitter(rng)});
    }
  return out;
}

double distance_to(const Line& l, const Vec3& p) {
  const Eigen::Vector3d x(p[0], p[1], p[2]);
  const double s = std::clamp((x - l.through).dot(l.direction), l.from, l.to);
  return (x - l.through - s * l.direction).norm();
}

// The line a centreline follows: the one its points lie nearest on the whole (its index),
// with the farthest any of its points lies from it.
std::pair<std::size_t, double> followed(const std::vector<Line>& lines,
                                        const std::vector<Vec3>& centreline) {
  std::size_t best = 0;
  double best_worst = 1e9;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    double worst = 0;
    for (const Vec3& p : centreline)
      worst = std::max(worst, distance_to(lines[k], p));
    if (worst < best_worst)
      best_worst = worst, best = k;
  }
  return {best, best_worst};
}

double path_length(const std::vector<Vec3>& line) {
  double length = 0;
  for (std::size_t k = 1; k < line.size(); ++k)
    length += std::hypot(line[k][0] - line[k - 1][0], line[k][1] - line[k - 1][1],
                         line[k][2] - line[k - 1][2]);
  return length;
}

TEST(TreeCentrelines, TwoTunnelsThatCrossAreEachStraightThroughTheCrossing) {
  // Tunnel A runs down at 35° toward +x and tunnel B at 40° toward +y; they cross at X,
  // 35 mm down A and 20 mm down B. Below X, A goes on for 20 mm and B for 35 mm, so the
  // longest path of the tree (70 mm) turns at X from A's top into B's bottom, by 68°.
  // Ants dig straight on: A and B are the tunnels, each whole, and nothing else is.
  const Eigen::Vector3d x(0.040, 0.040, 0.030);
  const std::vector<Line> truth = {{x, unit_down(35, 0), -0.035, 0.020},
                                   {x, unit_down(40, 90), -0.020, 0.035}};
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const std::vector<Vec3> nodes = centres_along(truth, 0.003, seed);
    const std::vector<std::vector<Vec3>> lines = tree_centrelines(nodes, centreline_rules({}));
    ASSERT_EQ(lines.size(), 2u) << "seed " << seed;
    bool seen[2] = {false, false};
    for (const std::vector<Vec3>& line : lines) {
      const auto [which, worst] = followed(truth, line);
      seen[which] = true;
      EXPECT_LT(worst, 0.003) << "seed " << seed << ", tunnel " << which;
      EXPECT_GT(path_length(line), 0.9 * (truth[which].to - truth[which].from))
          << "seed " << seed << ", tunnel " << which;
      EXPECT_GT(line.front()[2], line.back()[2]) << "from its mouth, seed " << seed;
    }
    EXPECT_TRUE(seen[0] && seen[1]) << "seed " << seed;
  }
}

TEST(TreeCentrelines, ABranchOffAStraightTunnelStaysABranchFromItsJunction) {
  // A straight tunnel 60 mm down at 35°, and from 25 mm down it a branch 25 mm long at 45°
  // toward another heading. The tunnel is whole and the branch starts at the junction; the
  // branch does not go on across the tunnel (no arm there goes its way).
  const Eigen::Vector3d mouth(0.010, 0.040, 0.060);
  const Eigen::Vector3d main_dir = unit_down(35, 0);
  const Eigen::Vector3d junction = mouth + 0.025 * main_dir;
  const std::vector<Line> truth = {{mouth, main_dir, 0, 0.060},
                                   {junction, unit_down(45, 70), 0.003, 0.025}};
  const std::vector<Vec3> nodes = centres_along(truth, 0.003, 4);
  const std::vector<std::vector<Vec3>> lines = tree_centrelines(nodes, centreline_rules({}));
  ASSERT_EQ(lines.size(), 2u);
  const auto [first, first_worst] = followed(truth, lines[0]);
  EXPECT_EQ(first, 0u);
  EXPECT_LT(first_worst, 0.0015);
  EXPECT_GT(path_length(lines[0]), 0.055);
  const auto [second, second_worst] = followed(truth, lines[1]);
  EXPECT_EQ(second, 1u);
  EXPECT_LT(second_worst, 0.0035);  // its first point is the junction, on the tunnel
  const Eigen::Vector3d start(lines[1].front()[0], lines[1].front()[1], lines[1].front()[2]);
  EXPECT_LT((start - junction).norm(), 0.004);
}

TEST(TreeCentrelines, WithNoLeastBranchEveryPointIsOnACentrelineAndItEnds) {
  // min_branch 0: every side twig is a branch of its own, until none is left.
  const Eigen::Vector3d junction(0.030, 0.030, 0.040);
  const std::vector<Line> truth = {{junction, unit_down(35, 0), -0.020, 0.020},
                                   {junction, unit_down(50, 120), 0.003, 0.012},
                                   {junction, unit_down(20, 240), 0.003, 0.009}};
  const std::vector<Vec3> nodes = centres_along(truth, 0.003, 5);
  TunnelParameters p;
  p.min_branch_mm = 0;
  const CentrelineRules rules = centreline_rules(p);
  const std::vector<std::vector<Vec3>> lines = tree_centrelines(nodes, rules);
  EXPECT_GE(lines.size(), 3u);
  for (const Vec3& x : nodes) {
    bool on = false;
    for (const std::vector<Vec3>& line : lines)
      on = on || std::find(line.begin(), line.end(), x) != line.end();
    EXPECT_TRUE(on);
  }
}

}  // namespace
}  // namespace burrow::tunnel
