#include "burrow/tunnel/dug_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "burrow/error.h"

namespace burrow::tunnel {

DugSpace::DugSpace(const GrainTable& grains, const Excavation& excavation) {
  const std::size_t n = grains.size();
  if (n == 0)
    return;
  constexpr double infinity = std::numeric_limits<double>::infinity();
  Vec3 lo{infinity, infinity, infinity}, hi{-infinity, -infinity, -infinity};
  for (std::size_t r = 0; r < n; ++r) {
    const Vec3& c = grains.centroid[r];
    if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]))
      throw ParameterError("grain " + std::to_string(grains.id[r]) +
                           ": its centroid is not finite; expected a position in metres");
    for (int a = 0; a < 3; ++a)
      lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
  }
  // About one grain per cell: the mean spacing over the bounding box, so that the nearest
  // grain is usually in the first ring of cells.
  Vec3 extent{};
  for (int a = 0; a < 3; ++a)
    extent[a] = std::max(hi[a] - lo[a], 1e-9);
  cell_ = std::max(std::cbrt(extent[0] * extent[1] * extent[2] / double(n)), 1e-9);
  origin_ = lo;
  // Grains spread over a plane or a line would make that spacing tiny and the cells
  // countless: at most eight cells a grain.
  for (;;) {
    for (int a = 0; a < 3; ++a)
      dims_[a] = static_cast<std::int64_t>(extent[a] / cell_) + 1;
    if (double(dims_[0]) * double(dims_[1]) * double(dims_[2]) <= 8.0 * double(n) + 64)
      break;
    cell_ *= 1.25;
  }
  const auto cell_of = [&](const Vec3& c, int a) {
    return std::clamp(static_cast<std::int64_t>((c[a] - origin_[a]) / cell_), std::int64_t{0},
                      dims_[a] - 1);
  };
  const auto cells = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
  offsets_.assign(cells + 1, 0);
  std::vector<std::size_t> cell_of_row(n);
  for (std::size_t r = 0; r < n; ++r) {
    const Vec3& c = grains.centroid[r];
    cell_of_row[r] = static_cast<std::size_t>(index(cell_of(c, 0), cell_of(c, 1), cell_of(c, 2)));
    ++offsets_[cell_of_row[r] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c)
    offsets_[c + 1] += offsets_[c];
  points_.resize(n);
  removed_.resize(n);
  std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (std::size_t r = 0; r < n; ++r) {
    const std::uint32_t at = fill[cell_of_row[r]]++;
    const Vec3& c = grains.centroid[r];
    points_[at] = c;
    removed_[at] = r < excavation.removal_frame.size() && excavation.removal_frame[r] >= 0;
  }
}

bool DugSpace::dug(const Vec3& x) const {
  if (points_.empty())
    return false;
  std::int64_t c[3];
  for (int a = 0; a < 3; ++a)
    c[a] = std::clamp(static_cast<std::int64_t>(std::floor((x[a] - origin_[a]) / cell_)),
                      std::int64_t{0}, dims_[a] - 1);
  double best = std::numeric_limits<double>::infinity();
  bool removed = false;
  const std::int64_t rings = std::max({dims_[0], dims_[1], dims_[2]});
  for (std::int64_t r = 0; r <= rings; ++r) {
    for (std::int64_t k = std::max<std::int64_t>(0, c[2] - r);
         k <= std::min(dims_[2] - 1, c[2] + r); ++k)
      for (std::int64_t j = std::max<std::int64_t>(0, c[1] - r);
           j <= std::min(dims_[1] - 1, c[1] + r); ++j)
        for (std::int64_t i = std::max<std::int64_t>(0, c[0] - r);
             i <= std::min(dims_[0] - 1, c[0] + r); ++i) {
          // Only the shell of ring r: the inner cells were searched before.
          if (std::max({std::abs(i - c[0]), std::abs(j - c[1]), std::abs(k - c[2])}) != r)
            continue;
          const auto cell = static_cast<std::size_t>(index(i, j, k));
          for (std::uint32_t p = offsets_[cell]; p < offsets_[cell + 1]; ++p) {
            const Vec3& q = points_[p];
            const double d = (q[0] - x[0]) * (q[0] - x[0]) + (q[1] - x[1]) * (q[1] - x[1]) +
                             (q[2] - x[2]) * (q[2] - x[2]);
            if (d < best)
              best = d, removed = removed_[p] != 0;
          }
        }
    // Cells of later rings lie at least r cells away along one axis, from x or, where x
    // is outside the grid, from the grid's face nearest to it.
    const double bound = double(r) * cell_;
    if (best <= bound * bound)
      break;
  }
  return removed;
}

bool DugSpace::line_is_dug(const Vec3& a, const Vec3& b, double step) const {
  const double length = std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
  const auto points = static_cast<int>(std::ceil(length / step));
  for (int k = 1; k < points; ++k) {
    const double f = double(k) / double(points);
    if (!dug({a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])}))
      return false;
  }
  return true;
}

bool DugSpace::in_section(const Vec3& point, const Vec3& tangent, const Vec3& x, double half_width,
                          double reach) const {
  const double d[3] = {x[0] - point[0], x[1] - point[1], x[2] - point[2]};
  // The slab and the reach first: they are cheap, the dug-space test is not.
  return std::abs(d[0] * tangent[0] + d[1] * tangent[1] + d[2] * tangent[2]) <= half_width &&
         std::hypot(d[0], d[1], d[2]) <= reach && line_is_dug(point, x, reach / 16);
}

}  // namespace burrow::tunnel
