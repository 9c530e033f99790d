#pragma once
// The small sample that Burrow generates by itself: spherical grains deposited into a
// frustum, a grey-value scan of them, their grain table and level-set avatars.
//
// It is what the README's first command runs on until the full synthetic experiment
// exists, and what tests use when they need a plausible project without input files.

#include <cstdint>

#include "burrow/model/project.h"
#include "burrow/progress.h"

namespace burrow::synth {

struct StarterOptions {
  std::uint64_t seed = 1;
  double container_bottom_radius_mm = 7.0;
  double container_top_radius_mm = 8.5;
  double container_height_mm = 12.0;
  double grain_radius_mm = 1.15;     ///< mean; the paper's sand is about 2.3 mm across
  double grain_radius_spread = 0.1;  ///< relative standard deviation of the radius
  std::int64_t grains = 120;         ///< grains to deposit (fewer if the container is full)
  double voxel_size_mm = 0.14;       ///< the paper's time-series resolution
};

/// Builds the project: a reference scan (uint8, pore 64 / solid 191 with partial-volume
/// edges, stored in the project), the container, the grain table measured from the
/// labels, and one sphere avatar per grain (analytic signed distance on a grid of
/// `parameters.avatar.min_cells_per_radius` cells per radius, Fibonacci surface nodes).
/// Grains are dropped one by one at random positions and come to rest on the floor or on
/// an earlier grain (sequential deposition without rolling).
[[nodiscard]] Project make_starter_project(const StarterOptions& options, Progress progress = {});

}  // namespace burrow::synth
