#pragma once
// The marker-controlled watershed of a solid mask, shared by segment_scan (slab by slab) and
// repair_labels (one suspected merge at a time). ITK inside: include it only from the
// translation units that already use ITK (see core/CMakeLists.txt on ITK's Eigen).

#include <itkImage.h>

#include <cstddef>
#include <cstdint>

#include "burrow/model/types.h"
#include "burrow/progress.h"

namespace burrow::segment::detail {

using FloatImage = itk::Image<float, 3>;
using MaskImage = itk::Image<std::uint8_t, 3>;
using LabelImage = itk::Image<std::uint32_t, 3>;

/// An allocated (not zeroed) image of `dims` voxels, in voxel units (spacing 1, origin 0).
[[nodiscard]] MaskImage::Pointer make_mask_image(Index3 dims);

struct MarkerWatershed {
  LabelImage::Pointer labels;  ///< 1..markers on the solid, 0 elsewhere; null when not flooded
  std::size_t markers = 0;     ///< h-maxima markers found
};

/// The Euclidean distance map of `solid` (1 = solid, voxel units), its h-maxima of depth
/// `h_voxels` as markers (regional maxima of the reconstruction, fully connected) and the
/// flood of the inverted distance from them, restricted to the solid (fully connected, no
/// watershed lines). Labels are numbered by their markers in memory order. With fewer than
/// `min_markers` markers it stops before the flood. Intermediate images are released as soon
/// as the next step has what it needs; the working set, ITK's filters' own buffers
/// included, is about 29 bytes a voxel (docs/performance.md).
/// Cancelling through `progress` throws Cancelled.
[[nodiscard]] MarkerWatershed marker_watershed(const MaskImage::Pointer& solid, double h_voxels,
                                               Progress progress = {}, std::size_t min_markers = 0);

}  // namespace burrow::segment::detail
