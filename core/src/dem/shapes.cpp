#include "burrow/dem/shapes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "burrow/avatar/level_set.h"
#include "vec_math.h"

namespace burrow::dem {

using namespace detail;

std::vector<Vec3> fibonacci_directions(std::size_t count) {
  if (count == 1)
    return {{1, 0, 0}};
  std::vector<Vec3> d(count);
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  for (std::size_t i = 0; i < count; ++i) {
    const double z = 1 - (2 * static_cast<double>(i) + 1) / static_cast<double>(count);
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    const double phi = golden * static_cast<double>(i);
    d[i] = {r * std::cos(phi), r * std::sin(phi), z};
  }
  return d;
}

namespace {

avatar::LevelSetGrid grid_around(const Vec3& half_extent, double spacing) {
  avatar::LevelSetGrid g;
  g.spacing = spacing;
  for (int d = 0; d < 3; ++d) {
    const double reach = half_extent[d] + 2 * spacing;
    g.dims[d] = static_cast<std::int64_t>(std::ceil(2 * reach / spacing)) + 1;
    g.origin[d] = -0.5 * static_cast<double>(g.dims[d] - 1) * spacing;
  }
  g.phi.resize(static_cast<std::size_t>(g.dims[0] * g.dims[1] * g.dims[2]));
  return g;
}

template <typename F>
void fill(avatar::LevelSetGrid& g, F f) {
  for (std::int64_t k = 0; k < g.dims[2]; ++k)
    for (std::int64_t j = 0; j < g.dims[1]; ++j)
      for (std::int64_t i = 0; i < g.dims[0]; ++i)
        g.phi[g.index(i, j, k)] =
            static_cast<float>(f(Vec3{g.origin[0] + static_cast<double>(i) * g.spacing,
                                      g.origin[1] + static_cast<double>(j) * g.spacing,
                                      g.origin[2] + static_cast<double>(k) * g.spacing}));
}

}  // namespace

std::uint32_t append_sphere(AvatarSet& set, double radius, double density,
                            const std::vector<Vec3>& node_directions, double cells_per_radius) {
  avatar::LevelSetGrid g = grid_around({radius, radius, radius}, radius / cells_per_radius);
  fill(g, [&](const Vec3& x) { return norm(x) - radius; });
  std::vector<std::array<float, 3>> nodes;
  for (const Vec3& d : node_directions)
    nodes.push_back({static_cast<float>(radius * d[0]), static_cast<float>(radius * d[1]),
                     static_cast<float>(radius * d[2])});
  const double mass = density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  const double I = 0.4 * mass * radius * radius;
  const auto index = static_cast<std::uint32_t>(set.size());
  set.append(index, g.dims, g.spacing, g.origin, g.phi, nodes, mass, {0, 0, 0}, {I, I, I},
             {1, 0, 0, 0});
  return index;
}

std::uint32_t append_ellipsoid(AvatarSet& set, const Vec3& semi_axes, double density,
                               std::size_t node_count, double cells_per_radius) {
  const double a = semi_axes[0], b = semi_axes[1], c = semi_axes[2];
  const double r_eq = std::cbrt(a * b * c);
  avatar::LevelSetGrid g = grid_around(semi_axes, r_eq / cells_per_radius);
  // (|x/a|² + … − 1) scaled to about a distance near the surface, then made exact.
  fill(g, [&](const Vec3& x) {
    const double q =
        std::sqrt(x[0] * x[0] / (a * a) + x[1] * x[1] / (b * b) + x[2] * x[2] / (c * c));
    return (q - 1) * std::min({a, b, c});
  });
  std::vector<float> scratch;
  avatar::reinitialise(g, scratch);
  std::vector<std::array<float, 3>> nodes;
  for (const Vec3& d : fibonacci_directions(node_count))
    nodes.push_back(
        {static_cast<float>(a * d[0]), static_cast<float>(b * d[1]), static_cast<float>(c * d[2])});
  const double mass = density * 4.0 / 3.0 * std::numbers::pi * a * b * c;
  const Vec3 inertia{mass / 5 * (b * b + c * c), mass / 5 * (a * a + c * c),
                     mass / 5 * (a * a + b * b)};
  const auto index = static_cast<std::uint32_t>(set.size());
  set.append(index, g.dims, g.spacing, g.origin, g.phi, nodes, mass, {0, 0, 0}, inertia,
             {1, 0, 0, 0});
  return index;
}

std::uint32_t append_box(AvatarSet& set, const Vec3& half, double density,
                         std::size_t nodes_per_edge, double cells_per_half) {
  const std::size_t n = std::max<std::size_t>(2, nodes_per_edge);
  avatar::LevelSetGrid g =
      grid_around(half, std::min({half[0], half[1], half[2]}) / cells_per_half);
  fill(g, [&](const Vec3& x) {
    const Vec3 q{std::abs(x[0]) - half[0], std::abs(x[1]) - half[1], std::abs(x[2]) - half[2]};
    const Vec3 outside{std::max(q[0], 0.0), std::max(q[1], 0.0), std::max(q[2], 0.0)};
    return norm(outside) + std::min(std::max({q[0], q[1], q[2]}), 0.0);
  });
  // The lattice points of an n × n × n grid over the box that lie on its surface.
  std::vector<std::array<float, 3>> nodes;
  const auto at = [&](std::size_t i, int d) {
    return -half[d] + 2 * half[d] * static_cast<double>(i) / static_cast<double>(n - 1);
  };
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = 0; i < n; ++i)
        if (i == 0 || j == 0 || k == 0 || i == n - 1 || j == n - 1 || k == n - 1)
          nodes.push_back({static_cast<float>(at(i, 0)), static_cast<float>(at(j, 1)),
                           static_cast<float>(at(k, 2))});
  const double a = half[0], b = half[1], c = half[2];
  const double mass = density * 8 * a * b * c;
  const Vec3 inertia{mass / 3 * (b * b + c * c), mass / 3 * (a * a + c * c),
                     mass / 3 * (a * a + b * b)};
  const auto index = static_cast<std::uint32_t>(set.size());
  set.append(index, g.dims, g.spacing, g.origin, g.phi, nodes, mass, {0, 0, 0}, inertia,
             {1, 0, 0, 0});
  return index;
}

}  // namespace burrow::dem
