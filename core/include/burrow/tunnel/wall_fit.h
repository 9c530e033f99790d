#pragma once
// A tunnel's centreline refitted as straight pieces whose wall separates the tunnel's removed
// grains from the kept grains around it (docs/algorithms.md "Straight walls"). Ants dig
// piecewise-linearly, and the kept grains say where the wall is: the removed centroids alone
// fix a piece's direction only to a few degrees.

#include <cstddef>
#include <span>
#include <vector>

#include "burrow/model/types.h"

namespace burrow::tunnel {

struct WallFitSettings {
  /// m: the curve is cut into straight pieces where a Douglas–Peucker simplification of it
  /// with this tolerance cuts it.
  double tolerance = 1.5e-3;
  /// How firmly each corner of the pieces stays where the curve put it: a corner moved by
  /// δ costs as much as a grain pushed δ · stiffness past the wall.
  double stiffness = 0.35;
  double margin = 0.4e-3;        ///< m: as wall_radius's margin
  double kept_weight = 1;        ///< grains each kept grain stands for (wall_radius)
  double diameter = 2.3e-3;      ///< m: about one grain diameter; sets which grains take part
  double knot_spacing = 2.5e-3;  ///< m: about one knot of the refitted spline per this length
  int max_iterations = 200;      ///< Levenberg–Marquardt steps at most
};

struct WallFit {
  std::vector<Vec3> corners;  ///< the straight pieces' ends, along the tunnel
  double radius = 0;          ///< m: the tube's wall radius
  std::vector<Vec3> knots;    ///< the refitted spline's knots; empty: no fit (keep the curve)
};

/// Refits the spline with control points `knots` (at least 4): its samples are cut into
/// straight pieces (`settings.tolerance`), and the pieces' corners and one wall radius ρ
/// are moved to minimise
///
///     Σ_inside max(0, d − ρ + m)² + w Σ_outside max(0, ρ + m − d)² + s² Σ_corners |c − c₀|²,
///
/// d a grain centre's distance from the pieces (a tube of straight segments with round
/// ends), m = `margin`, w = `kept_weight`, s = `stiffness` and c₀ the corners' starting
/// places — the wall radius's squared hinge, over the whole tunnel. `inside` are the removed
/// centroids of this tunnel (not another's, not surface clearing), `outside` the kept ones
/// around it; only grains within ρ₀ + 2 `diameter` of the starting pieces take part, ρ₀
/// the wall radius (tunnel::wall_radius) of those within 4 `diameter`. Levenberg–Marquardt
/// from the starting corners. The new knots lie evenly along the fitted pieces, about one
/// per `knot_spacing` (at least 4): the spline runs straight along each piece and rounds
/// its corners over about two knot spacings. No knots (keep the first curve) when no grains
/// of one kind lie near, or when the refitted curve strays from the first by more than
/// `diameter` anywhere or by more than a quarter of it in RMS: there the grains of two
/// tunnels mix (a crossing, another tunnel beyond an end) and pull the pieces off.
/// Independent of the order of `inside` and `outside`.
[[nodiscard]] WallFit fit_straight_walls(std::span<const Vec3> knots, std::span<const Vec3> inside,
                                         std::span<const Vec3> outside,
                                         const WallFitSettings& settings);

/// `count` (≥ 2) points evenly spaced in arc length along the polyline `corners` (at least
/// two, not all equal), from its first point to its last.
[[nodiscard]] std::vector<Vec3> points_along(std::span<const Vec3> corners, std::size_t count);

}  // namespace burrow::tunnel
