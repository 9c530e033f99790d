#pragma once
// Stage 1, second half: one level-set avatar per grain from the label volume
// (notes/science.md §1; docs/algorithms.md "Avatars").

#include <cstddef>
#include <cstdint>
#include <vector>

#include "burrow/model/avatar.h"
#include "burrow/model/grain_table.h"
#include "burrow/model/volume.h"
#include "burrow/params/parameters.h"
#include "burrow/progress.h"

namespace burrow::avatar {

struct AvatarBuild {
  AvatarSet avatars;                  ///< one per grain that gave a usable avatar, in row order
  std::vector<double> surface_area;   ///< m², per avatar
  std::vector<std::uint32_t> failed;  ///< grain ids without a usable avatar
};

/// Builds the avatar of every row of `grains` from `labels` (in-memory uint32, the
/// segmentation `grains` was measured from):
///
/// 1. the grain's voxels (label == id) as an indicator, smoothed by a Gaussian of σ =
///    `avatar.smoothing_voxels`, so that its ½ iso-surface is smooth rather than a
///    staircase (it lies on the faces between touching grains, so neighbours do not
///    overlap);
/// 2. a local grid in the grain's principal frame (from the table's orientation), with
///    spacing h = equivalent radius / `avatar.min_cells_per_radius` and two cells of
///    margin around the grain;
/// 3. ½ − indicator sampled trilinearly on that grid and re-initialised to a signed
///    distance (reinitialise());
/// 4. mass, centre of mass and inertia by smoothed-Heaviside integration (half-width
///    `avatar.heaviside_width_cells` cells, density `dem.density`); the grid origin is
///    shifted so that the body frame's origin is the centre of mass; the principal
///    moments are the diagonal of the integrated tensor in the grid frame;
/// 5. `avatar.surface_nodes` nodes spread evenly over the surface by farthest-point
///    sampling of surface points (grid samples near the surface projected onto it).
///
/// Grains are independent: they are built in parallel and the result does not depend on
/// the thread count. Throws FileError when `labels` is not an in-memory uint32 volume.
[[nodiscard]] AvatarBuild build_avatars(const Volume& labels, const GrainTable& grains,
                                        const Parameters& parameters, Progress progress = {});

/// Fills grains.surface_area and grains.sphericity (Wadell: π^⅓ (6V)^⅔ / A, V the
/// avatar's volume) from `build`; rows without an avatar keep 0, and their grains are
/// flagged grain_non_physical.
void apply_avatar_measurements(GrainTable& grains, const AvatarBuild& build, double density);

}  // namespace burrow::avatar
