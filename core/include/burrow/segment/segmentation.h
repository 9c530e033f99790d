#pragma once
// Stage 1, first half: from a grey-value scan to one label per grain
// (notes/science.md §1; docs/algorithms.md "Segmentation").

#include <cstddef>
#include <cstdint>
#include <vector>

#include "burrow/model/project.h"

#include "burrow/model/grain_table.h"
#include "burrow/model/volume.h"
#include "burrow/params/parameters.h"
#include "burrow/progress.h"

namespace burrow::segment {

/// The pore and solid peaks of a scan's grey-value histogram.
struct GreyPeaks {
  double pore = 0;   ///< grey value of the pore (lower) peak
  double solid = 0;  ///< grey value of the solid (upper) peak
};

/// Finds the two main peaks of the histogram of `scan` (any voxel type), ignoring the
/// darkest 2 % (air outside a container): the histogram is smoothed, the highest peak is
/// taken, and the other is the highest peak at least a fifth of the grey range away with a
/// valley between them below 70 % of the lower peak.
/// Throws FileError when the scan has fewer than two distinct values. A scan whose voxels
/// are not in memory is read from its file slab by slab (io::ScanSlabs), here and in
/// segment_scan.
/// With a defined `container`, only voxels inside it shrunk by one voxel count (the mask
/// segment_scan uses), tested voxel by voxel so that no mask of the scan is held.
[[nodiscard]] GreyPeaks find_grey_peaks(const Volume& scan, const Container& container = {});

/// One byte per voxel: 1 where the voxel centre lies inside `container` shrunk by
/// `margin` (m), 0 elsewhere (the wall and the outside).
[[nodiscard]] std::vector<std::uint8_t> container_mask(const Volume& scan,
                                                       const Container& container, double margin);

struct SegmentationResult {
  Volume labels;      ///< uint32, 0 outside grains, grains numbered 1..n
  GrainTable grains;  ///< measured from `labels`
  GreyPeaks peaks;
  std::size_t markers = 0;  ///< h-maxima markers found
  std::size_t specks_removed = 0;
  double solid_fraction = 0;  ///< solid voxels / voxels brighter than the pore peak's half
  std::size_t blocks = 1;     ///< slabs of z slices the watershed ran in
  /// Voxels two blocks both gave to a grain (the first block's grain keeps them); zero when
  /// the overlap is wide enough for the blocks to agree.
  std::size_t block_conflict_voxels = 0;
  /// Blocks run again with a wider overlap because the grains they own came too close to the
  /// edge of what they had read.
  std::size_t block_reruns = 0;
};

/// Normalises grey values (pore peak → `normalisation.pore_grey`, solid peak →
/// `normalisation.solid_grey`), binarises at their midpoint, computes the Euclidean
/// distance map of the solid (voxel units), takes the h-maxima of depth
/// `segmentation.h_maxima_voxels` as markers and floods the inverted distance from them
/// with a marker-controlled watershed (fully connected, no watershed lines) restricted to
/// the solid; labels with fewer than `segmentation.min_grain_voxels` voxels are removed.
/// Throws FileError for an empty, all-solid or NaN-filled scan or a non-positive voxel size.
///
/// Block-wise: the watershed runs on slabs of `segmentation.block_slices` z slices (0: as
/// many as `segmentation.block_memory_gb` holds, the whole scan when it fits), each read with
/// `segmentation.block_overlap_voxels` more slices below and above. A slab keeps the grains
/// whose mean voxel slice lies in the slices it owns; with an overlap a little larger than
/// the tallest grain these are the grains the whole-volume watershed finds, so the labels do
/// not depend on the block size. A slab whose kept grains come closer than half the tallest
/// one's height (plus two slices) to the edge of what it read reads further and runs again.
/// Grains are numbered by decreasing size (ties: first voxel in memory order). Throws
/// ParameterError when the memory allows no slab, or (with `block_slices` = 0) when a label
/// is so tall that its slab would need more than twice `block_memory_gb`.
/// With a defined `container` (the frustum's geometry in the scan's world frame), the
/// wall and the outside are masked out of the histogram and the segmentation; without it
/// the whole volume counts, which suits scans cropped to the sand.
[[nodiscard]] SegmentationResult segment_scan(const Volume& scan, const Parameters& parameters,
                                              const Container& container = {},
                                              Progress progress = {});

}  // namespace burrow::segment
