#pragma once
// Diagnostics and repair of a segmentation's two failures, as spam's label toolkit offers:
// a grain cut in two (over-segmentation) and two grains left as one (under-segmentation)
// (notes/science.md §1; docs/algorithms.md "Repairing splits and merges").

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "burrow/model/volume.h"
#include "burrow/progress.h"

namespace burrow::segment {

struct LabelRepairOptions {
  /// Two labels sharing a face larger than this fraction of the smaller one's
  /// equivalent cross-section (π r_eq²) are one grain cut in two. Grains that touch share
  /// up to two thirds of it in a blurred scan (the synthetic experiments: median 0.14, at
  /// most 0.67); a ball cut at its equator shares 1.6, a cap cut at half its radius 2.6.
  double merge_face_fraction = 1.0;
  /// A label whose inertia-equivalent ellipsoid (the ellipsoid with its mass and principal
  /// moments) is larger than the label by more than this fraction is two grains or more
  /// (an ellipsoid: 0; a cube: 0.127; two equal touching spheres: 0.22). A suspect is only
  /// changed when its re-split parts fit ellipsoids better.
  double split_excess = 0.15;
  /// h of the markers (voxels of the label's own distance map) that re-split a suspect.
  double split_h_voxels = 0.5;
  std::int64_t min_grain_voxels = 200;  ///< a re-split part smaller than this is not a grain
  bool repair = true;                   ///< false: diagnose only, leave the labels as they are
};

/// Labels are named as they are in the repaired volume (after renumbering): a joined pair
/// names the label both became, twice; a re-split label names its first part. With
/// `repair` false, as they are in the (unchanged) volume.
struct LabelRepairReport {
  std::vector<std::array<std::uint32_t, 2>> merged;  ///< label pairs joined
  std::vector<std::uint32_t> split;                  ///< labels cut into grains
  std::vector<std::uint32_t> unresolved;             ///< split suspects no re-split improved
  std::size_t labels_before = 0, labels_after = 0;
};

/// Finds (and with `repair`, mends) cut and merged grains in `labels` (in-memory uint32,
/// 0 background): pairs over `merge_face_fraction` are joined, transitively; then each
/// label over `split_excess` is re-segmented on its own (distance map, h-maxima of
/// `split_h_voxels`, marker watershed inside it) and replaced by its parts when there are
/// two or more of at least `min_grain_voxels` whose worst excess is below the label's.
/// The labels are renumbered 1..n by decreasing size. Deterministic. Throws FileError for
/// a volume that is not an in-memory uint32 volume.
LabelRepairReport repair_labels(Volume& labels, const LabelRepairOptions& options,
                                Progress progress = {});

/// The excess of a label's inertia-equivalent ellipsoid over its volume (see
/// LabelRepairOptions::split_excess): a solid ellipsoid's position covariance has the
/// eigenvalues a²/5, b²/5, c²/5, so the ellipsoid of the label's covariance `covariance`
/// (voxel², of its voxels as unit cubes: the centres' covariance plus 1/12 on the
/// diagonal; row-major 3 × 3) has volume 4/3 π √(125 det C); the excess is that over
/// `voxels`, less 1. 0 for an exact ellipsoid.
[[nodiscard]] double ellipsoid_excess(double voxels, const std::array<double, 9>& covariance);

}  // namespace burrow::segment
