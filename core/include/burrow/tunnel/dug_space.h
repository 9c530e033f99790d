#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "burrow/model/excavation.h"
#include "burrow/model/grain_table.h"

namespace burrow::tunnel {

/// The space the ants dug, as the Voronoi cells of the grains they removed (in any frame):
/// a point is dug when the grain nearest to it is a removed one. Two tunnels dug side by
/// side are apart in it, since the grains left standing between them own the space there.
/// Built once per grain table; queries are read-only (safe from several threads). Used by
/// the tunnel detection (clusters, cross sections) and by the cross-section views, so that
/// both show the same section.
class DugSpace {
 public:
  /// Throws ParameterError when a centroid is NaN or infinite.
  DugSpace(const GrainTable& grains, const Excavation& excavation);

  /// Whether the grain nearest to x was removed (false without grains).
  [[nodiscard]] bool dug(const Vec3& x) const;

  /// Whether every point of the segment from a to b, at most `step` (m) apart, is dug
  /// (the end points themselves are not tested).
  [[nodiscard]] bool line_is_dug(const Vec3& a, const Vec3& b, double step) const;

  /// Whether a removed grain at `x` belongs to the cross section at `point` with unit
  /// normal `tangent`: within `half_width` of that plane and `reach` of the point (m), and
  /// seen from the point through dug space (tested every reach/16), so that another
  /// tunnel's grains behind the wall between the two stay out. The tunnel analysis and the
  /// cross-section views take their sections' grains by this one test.
  [[nodiscard]] bool in_section(const Vec3& point, const Vec3& tangent, const Vec3& x,
                                double half_width, double reach) const;

  /// How many grains each kept grain of the table stands for: about 1 when the table holds
  /// every grain of the sample, about 7 for one that keeps one grain in seven of those never
  /// removed, as tests/data/exp1-removals.csv does. Estimated from balls about grains near
  /// the removed ones, of radius twice the removed grains' median spacing: a ball's kept
  /// grains fall by 1/w for each removed one more, and w is −1 over that slope (least
  /// squares over at most 4,000 balls taken evenly over the grid's cells, each cell's grains
  /// in order of position, so that it does not depend on the rows' order). 1 with fewer
  /// than two removed grains or none kept, and at least 1. docs/algorithms.md "Wall radius".
  [[nodiscard]] double kept_grain_weight() const { return kept_grain_weight_; }

  /// Appends to `out` the index of every grain within `radius` (m) of x; point(i) and
  /// removed(i) say where it is and whether the ants took it.
  void grains_within(const Vec3& x, double radius, std::vector<std::uint32_t>& out) const;
  [[nodiscard]] const Vec3& point(std::uint32_t i) const { return points_[i]; }
  [[nodiscard]] bool removed(std::uint32_t i) const { return removed_[i] != 0; }

  /// Cells of its grid: at most eight a grain (plus 64), whatever the grains' spread.
  [[nodiscard]] std::size_t cell_count() const {
    return offsets_.empty() ? 0 : offsets_.size() - 1;
  }

 private:
  // Cells of side cell_ over the grains' bounding box; the centroids of cell c's grains are
  // points_[offsets_[c] .. offsets_[c + 1]), and removed_ says which were removed.
  std::int64_t index(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return (k * dims_[1] + j) * dims_[0] + i;
  }
  // The cell holding x, or the grid's cell nearest to it.
  void cell_at(const Vec3& x, std::int64_t at[3]) const;
  // Calls visit(i, j, k) for the grid's cells at most `reach` cells from `at` along each axis.
  template <typename Visit>
  void for_cells_around(const std::int64_t at[3], std::int64_t reach, Visit&& visit) const;
  // The index into points_ of the point nearest to x among those `accept` takes, or
  // points_.size() when it takes none.
  template <typename Accept>
  std::size_t nearest(const Vec3& x, Accept&& accept) const;
  double estimate_kept_grain_weight() const;
  double cell_ = 1;
  Vec3 origin_{0, 0, 0};
  std::int64_t dims_[3] = {0, 0, 0};
  std::vector<std::uint32_t> offsets_;
  std::vector<Vec3> points_;
  std::vector<char> removed_;
  double kept_grain_weight_ = 1;
};

/// The weight a kept grain counts for in the wall radius: `kept_grain_weight` as set, or
/// the dug space's estimate where it is 0 (the default).
[[nodiscard]] inline double kept_grain_weight(double set_weight, const DugSpace& dug_space) {
  return set_weight > 0 ? set_weight : dug_space.kept_grain_weight();
}

}  // namespace burrow::tunnel
