#pragma once
// The container found in the scan itself (notes/science.md §1 "Container"), for scans
// whose frustum geometry the user does not give.

#include <cstddef>
#include <string>

#include "burrow/model/project.h"
#include "burrow/model/volume.h"
#include "burrow/progress.h"

namespace burrow::segment {

struct ContainerDetection {
  Container container;     ///< in the scan's world frame (m)
  std::size_t slices = 0;  ///< z slices with enough grain voxels to fit
  /// m: RMS distance of each slice's farthest grain voxels (per sector) inside the fitted
  /// wall — about half a grain for sand against a wall; much more says the fit is poor
  double rms_residual = 0;
};

/// Finds a container of the paper's kind — a frustum (or cylinder) with its axis along the
/// scan's z axis, its floor at the bottom of the sand — from the grains it holds: the
/// histogram valley below its brightest peak gives the grain voxels (specks of one voxel
/// dropped); in every z slice the farthest grain voxel in each of 72
/// sectors about the axis is a point on or just inside the wall; a circle fitted to those
/// points in each slice gives the axis (the median centre), a straight line through the
/// slices' radii the frustum, and the wall is then moved out to the upper envelope of the
/// points (grains touch it somewhere in every sector). The floor is a voxel and a half below
/// the lowest slice with grain voxels (at least a thousandth of a typical slice's); the
/// height runs to the top of the scan (the wall above the sand is
/// not needed to mask or simulate it). Grains need not fill the container's whole width
/// at every height, but most sectors of most slices must reach the wall. Throws FileError
/// naming the scan when it has too few grain slices to fit (fewer than 8 slices with grain
/// voxels in at least half the sectors), is flat, holds NaN or has no voxel size.
[[nodiscard]] ContainerDetection detect_container(const Volume& scan, const std::string& scan_name,
                                                  Progress progress = {});

}  // namespace burrow::segment
