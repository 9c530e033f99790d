// The contact normal taken from a grain's level set (continuous_gradient): continuous
// across cell faces where the trilinear interpolant's own gradient jumps, equal to the
// central differences at the grid's vertices, and the surface normal of a sphere to
// second order in the spacing.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "dem/trilinear_cell.h"

namespace burrow::dem::detail {
namespace {

struct Grid {
  std::int64_t n = 0;
  double spacing = 1;
  std::vector<float> phi;
  ShapeRef shape() const {
    ShapeRef s;
    s.phi = phi.data();
    s.nx = s.ny = s.nz = n;
    s.spacing = spacing;
    s.inv_spacing = 1 / spacing;
    s.origin = {0, 0, 0};
    return s;
  }
};

Grid random_grid(std::int64_t n, unsigned seed) {
  Grid g;
  g.n = n;
  g.phi.resize(static_cast<std::size_t>(n * n * n));
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> value(-1, 1);
  for (float& v : g.phi)
    v = value(random);
  return g;
}

/// The gradient at `p` (grid units) of the cell the point falls in, with the cell chosen
/// by `below` along axis `axis` when p lies on a face: the limit from that side.
Vec3 continuous_at(const ShapeRef& s, const Vec3& p, int axis, bool below) {
  std::int64_t index[3];
  double fraction[3];
  for (int d = 0; d < 3; ++d) {
    index[d] = static_cast<std::int64_t>(std::floor(p[d]));
    fraction[d] = p[d] - static_cast<double>(index[d]);
  }
  if (below) {
    index[axis] -= 1;
    fraction[axis] = 1;
  }
  return continuous_gradient(s, index[0], index[1], index[2], fraction[0], fraction[1],
                             fraction[2]);
}

/// The trilinear interpolant's derivative along `axis` at `p`, one-sided from the cell
/// below or above the face p lies on.
double trilinear_slope(const ShapeRef& s, const Vec3& p, int axis, bool below) {
  const double h = 1e-6;
  auto value = [&](Vec3 q) {
    std::int64_t index[3];
    double fraction[3];
    for (int d = 0; d < 3; ++d) {
      index[d] = static_cast<std::int64_t>(std::floor(q[d]));
      fraction[d] = q[d] - static_cast<double>(index[d]);
    }
    if (below && fraction[axis] < 0.5) {
      index[axis] -= 1;
      fraction[axis] += 1;
    }
    return TrilinearCell(s, index[0], index[1], index[2], fraction[0], fraction[1], fraction[2])
        .value();
  };
  Vec3 q = p;
  q[axis] += below ? -h : h;
  return below ? (value(p) - value(q)) / h : (value(q) - value(p)) / h;
}

TEST(DemLevelSetNormal, IsContinuousAcrossCellFacesWhereTheTrilinearGradientJumps) {
  const Grid grid = random_grid(8, 7);
  const ShapeRef s = grid.shape();
  std::mt19937 random(11);
  std::uniform_real_distribution<double> inside(1.0, 6.0);
  std::uniform_int_distribution<int> face(2, 5);
  double largest_trilinear_jump = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int axis = trial % 3;
    Vec3 p{inside(random), inside(random), inside(random)};
    p[axis] = face(random);  // on a face normal to `axis`
    const Vec3 from_below = continuous_at(s, p, axis, true);
    const Vec3 from_above = continuous_at(s, p, axis, false);
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(from_below[d], from_above[d], 1e-12) << "trial " << trial << ", axis " << d;
    largest_trilinear_jump =
        std::max(largest_trilinear_jump,
                 std::abs(trilinear_slope(s, p, axis, true) - trilinear_slope(s, p, axis, false)));
  }
  // The same points are kinks of the trilinear interpolant (random samples in [-1, 1]).
  EXPECT_GT(largest_trilinear_jump, 0.5);
}

TEST(DemLevelSetNormal, EqualsTheCentralDifferencesAtTheVertices) {
  const Grid grid = random_grid(6, 3);
  const ShapeRef s = grid.shape();
  auto at = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    return static_cast<double>(grid.phi[static_cast<std::size_t>(i + 6 * j + 36 * k)]);
  };
  for (std::int64_t i = 0; i < 5; ++i)
    for (std::int64_t j = 0; j < 5; ++j)
      for (std::int64_t k = 0; k < 5; ++k) {
        const Vec3 g = continuous_gradient(s, i, j, k, 0, 0, 0);
        const double expected_x =
            i == 0 ? at(1, j, k) - at(0, j, k) : 0.5 * (at(i + 1, j, k) - at(i - 1, j, k));
        const double expected_y =
            j == 0 ? at(i, 1, k) - at(i, 0, k) : 0.5 * (at(i, j + 1, k) - at(i, j - 1, k));
        const double expected_z =
            k == 0 ? at(i, j, 1) - at(i, j, 0) : 0.5 * (at(i, j, k + 1) - at(i, j, k - 1));
        EXPECT_NEAR(g[0], expected_x, 1e-12);
        EXPECT_NEAR(g[1], expected_y, 1e-12);
        EXPECT_NEAR(g[2], expected_z, 1e-12);
      }
  // On the far edge of the grid the difference is one-sided too.
  const Vec3 edge = continuous_gradient(s, 4, 2, 2, 1, 0, 0);
  EXPECT_NEAR(edge[0], at(5, 2, 2) - at(4, 2, 2), 1e-12);
}

TEST(DemLevelSetNormal, IsASpheresNormalToSecondOrderInTheSpacing) {
  // φ = |x − c| − R sampled on grids of 10 and 20 cells per radius: the normal's angular
  // error at points near the surface falls about four times when the spacing halves.
  auto worst_angle = [](double cells_per_radius) {
    const double radius = 1, h = radius / cells_per_radius;
    Grid grid;
    grid.n = static_cast<std::int64_t>(std::ceil(2 * radius / h)) + 5;
    grid.spacing = h;
    const double c = 0.5 * static_cast<double>(grid.n - 1) * h;
    grid.phi.resize(static_cast<std::size_t>(grid.n * grid.n * grid.n));
    for (std::int64_t k = 0; k < grid.n; ++k)
      for (std::int64_t j = 0; j < grid.n; ++j)
        for (std::int64_t i = 0; i < grid.n; ++i) {
          const double x = static_cast<double>(i) * h - c, y = static_cast<double>(j) * h - c,
                       z = static_cast<double>(k) * h - c;
          grid.phi[static_cast<std::size_t>(i + grid.n * (j + grid.n * k))] =
              static_cast<float>(std::sqrt(x * x + y * y + z * z) - radius);
        }
    const ShapeRef s = grid.shape();
    std::mt19937 random(5);
    std::normal_distribution<double> gauss;
    std::uniform_real_distribution<double> depth(-0.05, 0.0);
    double worst = 0;
    for (int trial = 0; trial < 500; ++trial) {
      Vec3 u{gauss(random), gauss(random), gauss(random)};
      const double length = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
      const double r = radius + depth(random);
      Vec3 p;
      for (int d = 0; d < 3; ++d) {
        u[d] /= length;
        p[d] = (c + r * u[d]) / h;
      }
      const Vec3 g = continuous_at(s, p, 0, false);
      const double g_length = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
      const double cosine = (g[0] * u[0] + g[1] * u[1] + g[2] * u[2]) / g_length;
      worst = std::max(worst, std::acos(std::min(1.0, cosine)));
    }
    return worst;
  };
  const double coarse = worst_angle(10), fine = worst_angle(20);
  EXPECT_LT(coarse,
            0.5 * std::numbers::pi / 180);  // under half a degree at the avatars' resolution
  EXPECT_GT(coarse / fine, 3.0);            // second order: ideally 4
}

}  // namespace
}  // namespace burrow::dem::detail
