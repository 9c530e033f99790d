#pragma once
// Dense level sets on a regular local grid: sampling, re-initialisation to a signed
// distance and mass properties by smoothed-Heaviside integration (docs/algorithms.md
// "Avatars").

#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "burrow/model/avatar.h"
#include "burrow/model/types.h"

namespace burrow::avatar {

/// A read-only dense level set: sample (i, j, k) lies at origin + (i, j, k) · spacing and is
/// phi[i + dims[0] · (j + dims[1] · k)].
struct LevelSetRef {
  Index3 dims{0, 0, 0};
  double spacing = 0;  ///< m
  Vec3 origin{};       ///< m, in the frame the grid is defined in
  std::span<const float> phi;

  [[nodiscard]] static LevelSetRef of(const AvatarView& view) {
    return {view.grid_dims, view.grid_spacing, view.grid_origin, view.phi};
  }
};

/// An owned dense level set with the same layout as LevelSetRef.
struct LevelSetGrid {
  Index3 dims{0, 0, 0};
  double spacing = 0;  ///< m
  Vec3 origin{};       ///< m
  std::vector<float> phi;

  [[nodiscard]] LevelSetRef ref() const { return {dims, spacing, origin, phi}; }
  [[nodiscard]] std::size_t index(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return static_cast<std::size_t>(i + dims[0] * (j + dims[1] * k));
  }
};

struct LevelSetSample {
  double phi = 0;       ///< m
  Vec3 gradient{};      ///< of the trilinear interpolant (dimensionless, ≈ unit for a distance)
  bool inside = false;  ///< false when p lies outside the grid (phi and gradient are then 0)
};

/// φ and its gradient at `p` (same frame as the grid's origin) by trilinear interpolation.
[[nodiscard]] LevelSetSample sample(const LevelSetRef& grid, const Vec3& p);

/// Replaces φ, any function negative inside and positive outside a surface (its zero
/// level set), by the signed Euclidean distance to that surface, keeping the sign of
/// every sample. Surface points are found at the samples next to a sign change by a
/// Newton step along the central-difference gradient (or, where that fails, at the
/// linear zero crossing of the nearest grid edge), then propagated to every other
/// sample as closest points by one forward and one backward raster sweep over the 26
/// neighbours. Within three cells of the surface each closest point is then refined
/// (tangent-plane projection pulled back onto the zero level set of the trilinear
/// interpolant of the input), which makes the result exact for planes and leaves there
/// only the interpolant's own error; beyond, where closest points are only propagated,
/// the error stays below half a cell (tests/core/test_avatar.cpp). A grid without a sign
/// change is left as it is.
/// `scratch` is grown as needed and reused, so a worker thread allocates once.
void reinitialise(LevelSetGrid& grid, std::vector<float>& scratch);

/// Mass properties of the solid { φ < 0 } with density `density` (kg/m³), integrating
/// the smoothed Heaviside H(−φ) of half-width `heaviside_width` (m) over the cells:
/// H(s) = 0 for s < −ε, 1 for s > ε, ½ + s/2ε + sin(πs/ε)/2π between. The surface area is
/// the integral of the matching smoothed delta δ(φ) (|∇φ| = 1 for a distance).
struct MassProperties {
  double volume = 0;        ///< m³
  double mass = 0;          ///< kg
  double surface_area = 0;  ///< m²
  Vec3 center_of_mass{};    ///< m, in the grid's frame
  /// About the centre of mass, in the grid's frame: xx, yy, zz, xy, xz, yz (kg·m²).
  std::array<double, 6> inertia{};
};
[[nodiscard]] MassProperties integrate_mass_properties(const LevelSetRef& grid, double density,
                                                       double heaviside_width);

}  // namespace burrow::avatar
