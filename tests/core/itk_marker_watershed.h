#pragma once
// The recipe of the core's marker watershed built from ITK's filters (Maurer's distance map,
// h-maxima, regional maxima, connected components, Beare's morphological watershed): the
// independent implementation test_marker_watershed.cpp checks the core's against. The
// header holds no ITK, so that tests which include the system's Eigen may include it.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "burrow/model/types.h"

namespace burrow::test {

struct ItkWatershed {
  std::vector<std::uint32_t> labels;  ///< 1..markers on the solid, 0 elsewhere
  std::size_t markers = 0;
};

/// The watershed the core ran with ITK until session 12: distance inside the solid to its
/// contour (Maurer, voxel units), h-maxima of depth `h_voxels` as markers, the flood of the
/// inverted distance restricted to the solid (fully connected, no lines).
[[nodiscard]] ItkWatershed itk_marker_watershed(std::span<const std::uint8_t> solid, Index3 dims,
                                                double h_voxels);

}  // namespace burrow::test
