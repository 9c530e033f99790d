#pragma once
// The marker-controlled watershed of a solid mask, shared by segment_scan (slab by slab) and
// repair_labels (one suspected merge at a time): an exact Euclidean distance map, h-maxima
// markers and a flood from them, on flat arrays that the caller keeps from one run to the
// next. No ITK: ITK's filters held about 29 bytes a voxel and allocated them afresh for every
// slab; this holds 10 (docs/performance.md, "Block-wise segmentation").

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "burrow/model/large_array.h"
#include "burrow/model/types.h"
#include "burrow/progress.h"

namespace burrow::segment::detail {

/// The buffers of one watershed. Keep one from slab to slab: the buffers only grow, so the
/// memory is allocated (and its pages faulted in) once. Huge pages (LargeVector): the flood
/// reads a level's voxels all over the block, and with 4 KiB pages most reads missed the TLB.
struct Watershed {
  /// Bytes a voxel the buffers hold: the squared distance (2), the h-maxima reconstruction (4)
  /// and the labels (4). The flood's queue holds only the front of the flood.
  static constexpr double bytes_per_voxel = 10;

  Index3 dims{};
  /// The index of the block's first voxel in the whole scan, so that a block breaks the
  /// flood's ties as the whole scan would.
  std::uint64_t first_voxel = 0;
  /// In: 1 on the solid, 0 elsewhere (see `solid_mask`). Out: the squared Euclidean distance,
  /// in voxels², from each solid voxel's centre to the nearest non-solid voxel's centre
  /// (outside the volume counts as solid), capped at 65,535 (a distance of 255.998 voxels).
  LargeVector<std::uint16_t> squared_distance;
  /// Out: 1..markers on the solid, numbered by their markers' first voxel in memory order;
  /// 0 elsewhere. Empty when the flood did not run (fewer markers than asked for).
  LargeVector<std::uint32_t> labels;
  std::size_t markers = 0;  ///< h-maxima markers found

  /// Sizes the buffers for `dims` voxels (x fastest) and returns the mask to fill with 1 on
  /// the solid and 0 elsewhere.
  [[nodiscard]] std::span<std::uint16_t> solid_mask(Index3 dims);

  // Scratch, kept for the next run.
  LargeVector<float> reconstruction;
  std::vector<std::uint64_t> queue;
  std::vector<std::vector<std::uint64_t>> levels;
  struct FloodClaim {
    std::uint64_t voxel;
    std::uint32_t label;
    std::uint16_t depth;  ///< squared distance of the voxel that reached it
    std::uint64_t from;   ///< that voxel, which breaks a tie of depths (tie_rank)
  };
  std::vector<FloodClaim> claims;
};

/// On the mask that `w.solid_mask` returned: the exact Euclidean distance map of the solid
/// (Felzenszwalb and Huttenlocher's lower envelopes along x, y and z, in parallel), its
/// h-maxima of depth `h_voxels` as markers (the regional maxima, fully connected, of the
/// distance's reconstruction by dilation from the distance less h; Vincent's hybrid
/// algorithm), and the flood of the inverted distance from them, restricted to the solid
/// (fully connected, no watershed lines). Each level floods in waves, every grain's front
/// advancing a voxel a wave; a voxel two grains reach in one wave joins the one whose
/// reaching voxel lies deeper, a tie of depths broken by a hash of the two voxels' indices
/// in the scan (`first_voxel` onwards). The distance's
/// levels are its integer squared values, so the flood's queue is a bucket per level. With
/// fewer than `min_markers` markers it stops before the flood and leaves `w.labels` empty.
/// The result does not depend on the number of threads. Cancelling through `progress`
/// throws Cancelled.
void marker_watershed(Watershed& w, double h_voxels, Progress progress = {},
                      std::size_t min_markers = 0);

}  // namespace burrow::segment::detail
