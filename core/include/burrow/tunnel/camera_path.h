#pragma once
// Camera poses along a tunnel for the ant's-eye flythrough: the camera rides the spline,
// looks along it, and its up vector is carried by parallel transport (a rotation-minimising
// frame), so it never flips where the tunnel turns through the vertical, as a Frenet frame
// or a fixed "z up" would.

#include <span>
#include <vector>

#include "burrow/model/tunnel.h"
#include "burrow/model/types.h"

namespace burrow::tunnel {

struct CameraPose {
  Vec3 position{0, 0, 0};  ///< m
  Vec3 forward{0, 0, 1};   ///< unit, the view direction
  Vec3 up{0, 1, 0};        ///< unit, ⟂ forward
  double arc_length{0};    ///< m from the tunnel's start
};

/// Up vectors carried along the unit `tangents` at `positions` by the double-reflection
/// method (Wang, Jüttler, Zheng & Liu, ACM TOG 27, 2008): each is the previous one reflected
/// twice, which rotates it with the tangent and adds no twist about it. The first is
/// `initial_up` made ⟂ the first tangent (any ⟂ direction when it is parallel). On a planar
/// curve an up vector normal to the plane stays exactly that normal.
[[nodiscard]] std::vector<Vec3> parallel_transport_up(std::span<const Vec3> positions,
                                                      std::span<const Vec3> tangents,
                                                      const Vec3& initial_up);

/// Poses every `step_m` (> 0) of arc length from the tunnel's mouth (knot 0) to its end.
/// The camera looks at the point `look_ahead_m` (≥ 0) further along the curve (along the
/// tangent when 0 or past the end); its up starts as the world z projected ⟂ the tangent
/// (world x for a vertical start) and is parallel-transported from there. Throws
/// ParameterError for a tunnel with fewer than 4 knots or a non-positive step.
[[nodiscard]] std::vector<CameraPose> flythrough_path(const Tunnel& tunnel, double step_m,
                                                      double look_ahead_m);

}  // namespace burrow::tunnel
