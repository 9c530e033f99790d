#include "burrow/tunnel/dug_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "burrow/error.h"

namespace burrow::tunnel {

void DugSpace::cell_at(const Vec3& x, std::int64_t at[3]) const {
  for (int a = 0; a < 3; ++a)
    at[a] = std::clamp(static_cast<std::int64_t>(std::floor((x[a] - origin_[a]) / cell_)),
                       std::int64_t{0}, dims_[a] - 1);
}

template <typename Visit>
void DugSpace::for_cells_around(const std::int64_t at[3], std::int64_t reach, Visit&& visit) const {
  for (std::int64_t k = std::max<std::int64_t>(0, at[2] - reach);
       k <= std::min(dims_[2] - 1, at[2] + reach); ++k)
    for (std::int64_t j = std::max<std::int64_t>(0, at[1] - reach);
         j <= std::min(dims_[1] - 1, at[1] + reach); ++j)
      for (std::int64_t i = std::max<std::int64_t>(0, at[0] - reach);
           i <= std::min(dims_[0] - 1, at[0] + reach); ++i)
        visit(i, j, k);
}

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
  const auto cells = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
  offsets_.assign(cells + 1, 0);
  std::vector<std::size_t> cell_of_row(n);
  for (std::size_t r = 0; r < n; ++r) {
    const Vec3& c = grains.centroid[r];
    std::int64_t at[3];
    cell_at(c, at);
    cell_of_row[r] = static_cast<std::size_t>(index(at[0], at[1], at[2]));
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
  // Each cell's grains in order of position, not of the rows: what is taken in that order
  // (the weight's samples below) then does not depend on the rows' order. A few a cell.
  const auto before = [&](std::size_t p, std::size_t q) {
    return points_[p] < points_[q] || (points_[p] == points_[q] && removed_[p] < removed_[q]);
  };
  for (std::size_t c = 0; c < cells; ++c)
    for (std::size_t i = offsets_[c] + 1; i < offsets_[c + 1]; ++i)
      for (std::size_t j = i; j > offsets_[c] && before(j, j - 1); --j) {
        std::swap(points_[j], points_[j - 1]);
        std::swap(removed_[j], removed_[j - 1]);
      }
  kept_grain_weight_ = estimate_kept_grain_weight();
}

double DugSpace::estimate_kept_grain_weight() const {
  const std::size_t n = points_.size();
  const auto removed_count =
      static_cast<std::size_t>(std::count(removed_.begin(), removed_.end(), 1));
  if (removed_count < 2 || removed_count == n)
    return 1;
  const auto distance = [&](std::size_t p, std::size_t q) {
    const Vec3 &a = points_[p], &b = points_[q];
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  };
  // The spacing of the removed grains, which the ants took all of.
  std::vector<double> spacings;
  const std::size_t removed_stride = std::max<std::size_t>(1, removed_count / 2000);
  std::size_t seen = 0;
  for (std::uint32_t p = 0; p < n; ++p) {
    if (removed_[p] == 0 || seen++ % removed_stride != 0)
      continue;
    spacings.push_back(distance(
        p, nearest(points_[p], [&](std::size_t q) { return q != p && removed_[q] != 0; })));
  }
  const auto middle = spacings.begin() + static_cast<std::ptrdiff_t>(spacings.size() / 2);
  std::nth_element(spacings.begin(), middle, spacings.end());
  const double radius = 2 * *middle;
  if (!(radius > 0))
    return 1;
  // Balls of that radius about grains near the removed ones, wholly inside the grains' box. Each
  // holds r removed and k kept grains besides its centre. Were every grain in the table, a
  // ball's grains would number about the same whatever the share of removed ones: k falls by
  // one for each removed grain more. A table that keeps one grain in w of those never
  // removed loses 1/w of a kept grain per removed one, so w = −1 / (the slope of k on r).
  constexpr double infinity = std::numeric_limits<double>::infinity();
  Vec3 lo{infinity, infinity, infinity}, hi{-infinity, -infinity, -infinity};
  for (const Vec3& x : points_)
    for (int a = 0; a < 3; ++a)
      lo[a] = std::min(lo[a], x[a]), hi[a] = std::max(hi[a], x[a]);
  for (int a = 0; a < 3; ++a)
    lo[a] += radius, hi[a] -= radius;
  // Near the tunnels: in a cell within two radii (rounded up to whole cells) of a cell that
  // holds a removed grain. Marked from the removed grains' cells, so that grains far from
  // any removed one cost nothing.
  const auto reach = static_cast<std::int64_t>(std::ceil(radius / cell_));
  std::vector<char> near_removed(offsets_.size() - 1, 0);
  for (std::int64_t k = 0; k < dims_[2]; ++k)
    for (std::int64_t j = 0; j < dims_[1]; ++j)
      for (std::int64_t i = 0; i < dims_[0]; ++i) {
        const auto cell = static_cast<std::size_t>(index(i, j, k));
        bool holds_removed = false;
        for (std::uint32_t p = offsets_[cell]; p < offsets_[cell + 1] && !holds_removed; ++p)
          holds_removed = removed_[p] != 0;
        if (!holds_removed)
          continue;
        const std::int64_t at[3] = {i, j, k};
        for_cells_around(at, 2 * reach, [&](std::int64_t a, std::int64_t b, std::int64_t c) {
          near_removed[static_cast<std::size_t>(index(a, b, c))] = 1;
        });
      }
  std::vector<std::uint32_t> centres;
  for (std::uint32_t p = 0; p < n; ++p) {
    const Vec3& x = points_[p];
    bool inside = true;
    for (int a = 0; a < 3; ++a)
      inside = inside && x[a] >= lo[a] && x[a] <= hi[a];
    std::int64_t at[3];
    cell_at(x, at);
    if (inside && near_removed[static_cast<std::size_t>(index(at[0], at[1], at[2]))] != 0)
      centres.push_back(p);
  }
  const std::size_t stride = std::max<std::size_t>(1, centres.size() / 4000);
  double sum_r = 0, sum_k = 0, sum_rr = 0, sum_rk = 0, balls = 0;
  std::vector<std::uint32_t> ball;
  for (std::size_t c = 0; c < centres.size(); c += stride) {
    const std::uint32_t self = centres[c];
    ball.clear();
    grains_within(points_[self], radius, ball);
    double r = 0, k = 0;
    for (const std::uint32_t p : ball)
      if (p != self)
        (removed_[p] != 0 ? r : k) += 1;
    sum_r += r, sum_k += k, sum_rr += r * r, sum_rk += r * k, balls += 1;
  }
  if (balls < 2)
    return 1;
  const double covariance = sum_rk / balls - (sum_r / balls) * (sum_k / balls);
  const double variance = sum_rr / balls - (sum_r / balls) * (sum_r / balls);
  if (!(variance > 0) || !(covariance < 0))
    return 1;
  return std::max(1.0, -variance / covariance);
}

template <typename Accept>
std::size_t DugSpace::nearest(const Vec3& x, Accept&& accept) const {
  std::int64_t c[3];
  cell_at(x, c);
  double best = std::numeric_limits<double>::infinity();
  std::size_t found = points_.size();
  const std::int64_t rings = std::max({dims_[0], dims_[1], dims_[2]});
  for (std::int64_t r = 0; r <= rings; ++r) {
    // for_cells_around written out: this search is the tunnel analysis's hottest loop, and
    // through the lambda it measured 2–3 % slower.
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
            if (d < best && accept(p))
              best = d, found = p;
          }
        }
    // Cells of later rings lie at least r cells away along one axis, from x or, where x
    // is outside the grid, from the grid's face nearest to it.
    const double bound = double(r) * cell_;
    if (best <= bound * bound)
      break;
  }
  return found;
}

void DugSpace::grains_within(const Vec3& x, double radius, std::vector<std::uint32_t>& out) const {
  if (points_.empty())
    return;
  std::int64_t at[3];
  cell_at(x, at);
  const auto reach = static_cast<std::int64_t>(std::ceil(radius / cell_));
  for_cells_around(at, reach, [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    const auto cell = static_cast<std::size_t>(index(i, j, k));
    for (std::uint32_t p = offsets_[cell]; p < offsets_[cell + 1]; ++p) {
      const Vec3& q = points_[p];
      if ((q[0] - x[0]) * (q[0] - x[0]) + (q[1] - x[1]) * (q[1] - x[1]) +
              (q[2] - x[2]) * (q[2] - x[2]) <=
          radius * radius)
        out.push_back(p);
    }
  });
}

bool DugSpace::dug(const Vec3& x) const {
  if (points_.empty())
    return false;
  const std::size_t p = nearest(x, [](std::size_t) { return true; });
  return removed_[p] != 0;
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
