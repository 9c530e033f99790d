#pragma once
// Tunnel centrelines as clamped uniform cubic B-splines whose control points are the
// tunnel's knots: moving one knot changes the curve only over the (at most four) spans it
// supports, which is what the app's knot editor relies on (notes/science.md §3).

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "burrow/model/tunnel.h"
#include "burrow/model/types.h"

namespace burrow::tunnel {

/// Position and first derivative (d/dt) of the clamped uniform cubic B-spline with control
/// points `knots` (at least 4) at t ∈ [0, 1] (clamped into it). The curve starts at the
/// first knot and ends at the last; its knot vector is 0,0,0,0, 1/s, …, (s−1)/s, 1,1,1,1
/// with s = knots − 3 spans.
struct CurvePoint {
  Vec3 position{};
  Vec3 derivative{};
};
[[nodiscard]] CurvePoint evaluate_spline(std::span<const Vec3> knots, double t);

/// The t-range [begin, end] of the curve that knot `k` influences.
[[nodiscard]] std::pair<double, double> knot_support(std::size_t knot_count, std::size_t k);

/// Least-squares knots (`knot_count` ≥ 4, ≤ points) of the spline through ordered
/// `points`, at the parameters `parameters` (increasing, in [0, 1]) or, without them, at
/// normalised chord length. Without `smoothing` a curve that is itself such a spline — a
/// cubic polynomial curve sampled at parameters affine in its own — is reproduced exactly;
/// with it (relative to the normal matrix's mean diagonal) a second-difference penalty
/// (a P-spline) smooths the curve and keeps knots over stretches without points defined.
/// Throws ParameterError for too few points, NaN or non-increasing parameters.
[[nodiscard]] std::vector<Vec3> fit_spline(std::span<const Vec3> points, std::size_t knot_count,
                                           std::optional<std::span<const double>> parameters = {},
                                           double smoothing = 0);

/// The digging angle (rad) of a direction: 90° − its angle with the vertical, so a vertical
/// tunnel digs at π/2 and a horizontal one at 0, whichever way it runs.
[[nodiscard]] double digging_angle(const Vec3& direction);

/// `count` (≥ 2) samples uniform in arc length from the curve's start to its end:
/// arc length, position, unit tangent and digging angle (radius and aspect ratio left for
/// the cross sections). Arc length tabulated at eight parameter intervals per span, each by
/// 16-point Gauss–Legendre quadrature; the inverse by Newton steps inside one interval,
/// solved to 1e-13 of the length.
[[nodiscard]] std::vector<TunnelSample> sample_by_arc_length(std::span<const Vec3> knots,
                                                             std::size_t count);

}  // namespace burrow::tunnel
