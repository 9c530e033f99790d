#pragma once
// Per-grain measurements from a label volume.

#include "burrow/model/grain_table.h"
#include "burrow/model/volume.h"
#include "burrow/progress.h"

namespace burrow::segment {

/// Measures every label > 0 of `labels` (VoxelType::uint32) and returns one row per
/// label in ascending label order.
///
/// - volume = voxel count × voxel volume (m³);
/// - centroid = mean of the voxel centres (m, world frame of `labels`);
/// - principal_inertia/orientation: eigen-decomposition of the inertia tensor of the
///   voxels as point masses of `density` (kg/m³) × voxel volume, plus each voxel's own
///   cube inertia; moments ascending, orientation maps the principal frame to the world;
/// - radius: largest distance from the centroid to a voxel centre of the grain plus half
///   the mean voxel edge (the paper's "max distance
///   centroid → surface", accurate to about half a voxel);
/// - flags: grain_cut_by_top / grain_cut_by_bottom when the grain touches the last /
///   first z slice.
/// Throws FileError when `labels` is not an in-memory uint32 volume with positive spacing.
[[nodiscard]] GrainTable measure_labels(const Volume& labels, double density,
                                        Progress progress = {});

}  // namespace burrow::segment
