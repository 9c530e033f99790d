#pragma once
// A tunnel: the knots a person can edit, and what is derived from them along the spline.

#include <cstdint>
#include <vector>

#include "burrow/model/types.h"

namespace burrow {

/// Everything derived at one sample point along the spline.
struct TunnelSample {
  double arc_length{0};     ///< m from the tunnel's start
  Vec3 position{0, 0, 0};   ///< m
  Vec3 tangent{0, 0, 1};    ///< unit
  double digging_angle{0};  ///< rad; 90° − angle(tangent, z): vertical π/2, horizontal 0
  double radius{0};         ///< m, cross-section radius (see docs/algorithms.md)
  double aspect_ratio{1};   ///< largest / smallest PCA eigenvalue of the cross section
  double moment_radius{0};  ///< m, the second-moment radius of the same points
  /// m, where the section's removed grains give way to the kept ones (tunnel::wall_radius);
  /// 0 where no kept grain is near
  double wall_radius{0};
  /// The tunnel's surface grains at its last frame within the cross section's slab.
  std::uint32_t surface_grain_count{0};
  friend bool operator==(const TunnelSample&, const TunnelSample&) = default;
};

/// A straight stretch of a tunnel (tunnel::straight_segments).
struct TunnelSegment {
  std::uint32_t first_sample{0}, last_sample{0};  ///< indices into Tunnel::samples
  double start_arc_length{0}, end_arc_length{0};  ///< m
  Vec3 direction{0, 0, -1};                       ///< unit, along the tunnel
  double digging_angle{0};                        ///< rad, asin |direction_z|
  double max_deviation{0};                        ///< m, of a sample from the stretch's line
  friend bool operator==(const TunnelSegment&, const TunnelSegment&) = default;
};

struct Tunnel {
  std::int32_t id{0};
  std::vector<Vec3> knots;              ///< m, ordered from the tunnel's mouth; the editable data
  bool locked{false};                   ///< refuses knot edits when true
  std::vector<TunnelSample> samples;    ///< derived from knots (300 by default)
  std::vector<TunnelSegment> segments;  ///< straight stretches, derived from the samples
  /// Tunnel-surface grains per sample set: GrainTable rows, concatenated per frame
  /// (surface_offsets has one entry per frame plus one).
  std::vector<std::uint32_t> surface_grains;
  std::vector<std::uint64_t> surface_offsets{0};

  friend bool operator==(const Tunnel&, const Tunnel&) = default;
};

}  // namespace burrow
