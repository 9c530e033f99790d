#pragma once
// Per-grain measurements from a label volume, whole or streamed slab by slab.

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "burrow/model/grain_table.h"
#include "burrow/model/volume.h"
#include "burrow/progress.h"

namespace burrow::segment {

/// Accumulates the measurements of `measure_labels` over z slabs of a label volume that
/// need not fit in memory: feed every slab to `add_moments`, call `finish_moments`, feed
/// every slab again to `add_radii`, then `table()`.
class LabelStatistics {
 public:
  /// `dims` are the whole volume's; `spacing`/`origin` in m; `density` in kg/m³.
  LabelStatistics(Index3 dims, Vec3 spacing, Vec3 origin, double density);
  ~LabelStatistics();
  LabelStatistics(const LabelStatistics&) = delete;
  LabelStatistics& operator=(const LabelStatistics&) = delete;

  /// Labels of slices z_begin .. z_begin + count − 1, x fastest.
  void add_moments(std::span<const std::uint32_t> slab, std::int64_t z_begin);
  /// Computes volumes, centroids, inertia and flags; rows in ascending label order.
  void finish_moments();
  void add_radii(std::span<const std::uint32_t> slab, std::int64_t z_begin);
  [[nodiscard]] const GrainTable& table();

 private:
  struct Accumulator;
  Index3 dims_;
  Vec3 spacing_, origin_;
  double density_;
  std::unordered_map<std::uint32_t, std::size_t> row_of_;  // label → accumulator, then → row
  std::vector<Accumulator> acc_;
  std::vector<std::uint32_t> ids_;
  std::vector<double> max_distance_;
  GrainTable table_;
  bool finished_ = false;
};

/// Measures every label > 0 of `labels` (VoxelType::uint32) and returns one row per
/// label in ascending label order.
///
/// - volume = voxel count × voxel volume (m³);
/// - centroid = mean of the voxel centres (m, world frame of `labels`);
/// - principal_inertia/orientation: eigen-decomposition of the inertia tensor of the
///   voxels as point masses of `density` (kg/m³) × voxel volume, plus each voxel's own
///   cube inertia; moments ascending, orientation maps the principal frame to the world;
/// - radius: largest distance from the centroid to a voxel centre of the grain plus half
///   the mean voxel edge (the paper's "max distance centroid → surface", accurate to
///   about half a voxel);
/// - flags: grain_cut_by_top / grain_cut_by_bottom when the grain touches the last /
///   first z slice.
/// Throws FileError when `labels` is not an in-memory uint32 volume with positive spacing.
[[nodiscard]] GrainTable measure_labels(const Volume& labels, double density,
                                        Progress progress = {});

}  // namespace burrow::segment
