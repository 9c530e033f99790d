#pragma once
// What the tunnels say as numbers: grain-size selection (removed against kept volumes,
// two-sample Kolmogorov–Smirnov), the distributions of digging angle and radius, and per
// tunnel its length, grains and excavated volume.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "burrow/model/project.h"
#include "burrow/tunnel/ks_test.h"

namespace burrow::tunnel {

/// Summary of a sample of values (NaN and non-positive radii left out by the callers).
struct Distribution {
  std::size_t count = 0;
  double mean = 0, p10 = 0, median = 0, p90 = 0;
};

[[nodiscard]] Distribution distribution(std::vector<double> values);

struct TunnelSummary {
  std::int32_t id = 0;
  double length = 0;                   ///< m, along the spline
  std::size_t removed_grains = 0;      ///< removed grains within reach of its centreline
  double removed_volume = 0;           ///< m³, their volume (0 when volumes are unknown)
  Distribution digging_angle;          ///< rad, over its samples
  Distribution radius;                 ///< m, hull radius over samples with a hull
  Distribution moment_radius;          ///< m
  Distribution wall_radius;            ///< m, over samples with kept grains near
  double tube_radius = 0;              ///< m, the tunnel as one tube (tube_radii); 0: none
  std::vector<double> segment_angles;  ///< rad, of its straight stretches
};

struct TunnelStatistics {
  std::size_t removed = 0, kept = 0;
  /// Whether the grains have volumes (a segmented project) — removal data imported from
  /// centroids alone has none, and then there is no size selection to test.
  bool volumes_known = false;
  KsResult volume_ks;                                              ///< removed against kept volumes
  double median_removed_volume = 0, median_kept_volume = 0;        ///< m³
  Distribution digging_angle, radius, moment_radius, wall_radius;  ///< over all tunnels' samples
  Distribution tube_radius;  ///< over the tunnels that have one
  std::vector<TunnelSummary> tunnels;
};

/// The statistics of a project's tunnels and removals. A grain belongs to a tunnel when
/// it was removed and lies within four cross-section half-widths of its centreline (the
/// same reach derive_tunnel uses).
[[nodiscard]] TunnelStatistics tunnel_statistics(const Project& project);
/// The same from the parts it reads (the app's Plots panel computes them on a worker from
/// a copy of the tunnels, which the GUI thread edits in place).
[[nodiscard]] TunnelStatistics tunnel_statistics(const std::vector<Tunnel>& tunnels,
                                                 const GrainTable& grains,
                                                 const Excavation& excavation,
                                                 const TunnelParameters& parameters);

}  // namespace burrow::tunnel
