#pragma once
// A tunnel's cross section at one point: removed-grain centroids near the plane normal to
// the tangent, projected onto it, their convex hull, its centre, radius and aspect ratio
// (notes/science.md §3; docs/algorithms.md "Tunnel cross sections" pins the definitions).

#include <array>
#include <span>
#include <vector>

#include "burrow/model/types.h"

namespace burrow::tunnel {

using Point2 = std::array<double, 2>;

/// The convex hull of `points`, counter-clockwise, without collinear points (Andrew's
/// monotone chain). Fewer than three distinct non-collinear points give what is there.
[[nodiscard]] std::vector<Point2> convex_hull(std::span<const Point2> points);

struct CrossSection {
  std::size_t points = 0;  ///< centroids projected
  Point2 centre{};         ///< area centroid of the hull (in-plane coordinates, m)
  /// Mean distance from the hull's boundary to its centre, averaged by arc length along
  /// the boundary: r = (1/P) ∮ |x − c| ds. A circle of radius r gives r; a square of
  /// half-side a gives 1.1478 a.
  double radius = 0;
  /// Burrow's second estimate, for sparse sections: √(2 n/(n−1) · mean |x − x̄|²) over the
  /// n projected points, which for points spread uniformly over a disc of radius R is R
  /// whatever n (the hull of a few such points lies well inside the disc). 0 for n < 2.
  double moment_radius = 0;
  /// Ratio of the largest to the smallest eigenvalue of the covariance of the projected
  /// points (PCA); a filled ellipse of semi-axes a > b gives (a/b)². Its square root is the
  /// ratio of the axes. 1 when degenerate.
  double eigenvalue_ratio = 1;
};

/// The cross section of the points `centroids` (m, world) within `half_width` of the plane
/// through `point` with normal `tangent` (unit). In-plane axes: e1 ⟂ tangent (the
/// horizontal direction when the tangent is not vertical), e2 = tangent × e1. With fewer
/// than three points, or collinear ones, the radius is 0.
[[nodiscard]] CrossSection cross_section(std::span<const Vec3> centroids, const Vec3& point,
                                         const Vec3& tangent, double half_width);

/// The same measures for points already in a plane.
[[nodiscard]] CrossSection planar_section(std::span<const Point2> points);

}  // namespace burrow::tunnel
