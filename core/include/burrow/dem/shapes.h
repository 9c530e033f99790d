#pragma once
// Analytic grain shapes as avatars, for the verification cases, the benchmark packings
// and scripts that want a simulation without a scan.

#include <cstdint>
#include <vector>

#include "burrow/model/avatar.h"
#include "burrow/model/types.h"

namespace burrow::dem {

/// `count` unit vectors spread evenly over the sphere (the Fibonacci lattice: equal-area
/// bands, golden-angle longitudes). count = 1 gives (1, 0, 0).
[[nodiscard]] std::vector<Vec3> fibonacci_directions(std::size_t count);

/// Appends a sphere of `radius` (m): exact signed distance on a grid of
/// `cells_per_radius` cells per radius with two cells of margin, nodes at
/// radius × `node_directions`, mass (4/3)πR³ρ and inertia (2/5)mR² (exact, not from the
/// grid, so analytic answers apply). Returns the new avatar's index.
std::uint32_t append_sphere(AvatarSet& set, double radius, double density,
                            const std::vector<Vec3>& node_directions, double cells_per_radius = 10);

/// Appends an ellipsoid with semi-axes along x, y, z of its principal frame: signed
/// distance by re-initialising the implicit function (avatar::reinitialise), nodes at the
/// Fibonacci directions scaled onto the surface, analytic mass and inertia
/// m/5 (b² + c², a² + c², a² + b²).
std::uint32_t append_ellipsoid(AvatarSet& set, const Vec3& semi_axes, double density,
                               std::size_t nodes, double cells_per_radius = 10);

/// Appends a box with half-extents `half` along x, y, z of its principal frame: exact
/// signed distance on a grid of `cells_per_half` cells per smallest half-extent, and
/// `nodes_per_edge` (≥ 2) nodes along each edge spaced evenly from corner to corner, so that
/// each face carries nodes_per_edge² nodes, its edges and corners included (shared with the
/// neighbouring faces, each node once). Analytic mass 8abcρ and inertia m/3 (b² + c², …).
std::uint32_t append_box(AvatarSet& set, const Vec3& half, double density,
                         std::size_t nodes_per_edge, double cells_per_half = 10);

}  // namespace burrow::dem
