#pragma once
// The paper's key finding made measurable: contact forces on the grains lining the
// excavated tunnels against those far from them, frame by frame (notes/science.md §5).

#include <cstdint>
#include <vector>

#include "burrow/model/project.h"

namespace burrow::analysis {

struct TunnelForceFrame {
  std::int32_t frame_index = 0;
  std::size_t removed_so_far = 0;  ///< grains excavated up to this frame
  std::size_t surface_grains = 0;  ///< present grains within `surface_distance` of one
  std::size_t far_grains = 0;      ///< present grains beyond `far_distance` of all
  double surface_mean_force = 0;   ///< N: mean over surface grains of Σ|contact force|
  double far_mean_force = 0;       ///< N: the same over far grains
  /// N: what the surface grains would carry if loaded like far grains at their height —
  /// the mean, over surface grains, of the far grains' mean load in the same height bin
  /// (one grain diameter). Load grows with depth, so this is the fair comparison.
  double depth_matched_far_force = 0;
  std::size_t depth_matched_grains = 0;  ///< surface grains whose bin has far grains
  /// Σ surface load / Σ depth-matched far load over those grains (NaN when none)
  double depth_matched_ratio = 0;
  /// surface / far (NaN when either group is empty)
  [[nodiscard]] double ratio() const;
};

/// For every simulation frame of `project`: a grain's load is the sum of the magnitudes of
/// its contact forces (grain–grain and grain–wall) in that frame; the excavated grains are
/// those whose removal frame is ≤ the frame's index, at their reference centroids; a
/// present grain (at its simulated position) within `surface_distance` (m, centre to
/// centre) of an excavated one lines the tunnel, one beyond `far_distance` of every
/// excavated grain is far. Frames without excavated grains report zero counts.
[[nodiscard]] std::vector<TunnelForceFrame> tunnel_forces(const Project& project,
                                                          double surface_distance,
                                                          double far_distance,
                                                          double height_bin = 2.3e-3);

}  // namespace burrow::analysis
