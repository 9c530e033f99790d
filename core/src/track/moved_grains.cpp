#include "burrow/track/moved_grains.h"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "parallel.h"
#include "track/grain_shapes.h"

namespace burrow::track {

namespace {

// Grains still present, hashed by centroid, to ask "is this point inside one of them?"
// (equivalent spheres: enough to tell a free place from an occupied one).
class PresentGrains {
 public:
  PresentGrains(const GrainTable& g, std::span<const std::uint8_t> present) : g_(g) {
    for (std::size_t r = 0; r < g.size(); ++r)
      cell_ = std::max(cell_, 2 * g.equivalent_radius[r]);
    for (std::size_t r = 0; r < g.size(); ++r)
      if (present[r])
        cells_[key(g.centroid[r][0], g.centroid[r][1], g.centroid[r][2])].push_back(r);
  }
  [[nodiscard]] bool occupied(const Eigen::Vector3d& x, std::size_t except) const {
    const auto c = [&](double v) { return static_cast<std::int64_t>(std::floor(v / cell_)); };
    for (std::int64_t dz = -1; dz <= 1; ++dz)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(pack(c(x.x()) + dx, c(x.y()) + dy, c(x.z()) + dz));
          if (it == cells_.end())
            continue;
          for (const std::size_t q : it->second) {
            const Vec3& p = g_.centroid[q];
            if (q != except &&
                (x - Eigen::Vector3d(p[0], p[1], p[2])).norm() < g_.equivalent_radius[q])
              return true;
          }
        }
    return false;
  }

 private:
  static std::uint64_t pack(std::int64_t i, std::int64_t j, std::int64_t k) {
    return (std::uint64_t(i + (1 << 20)) << 42) | (std::uint64_t(j + (1 << 20)) << 21) |
           std::uint64_t(k + (1 << 20));
  }
  std::uint64_t key(double x, double y, double z) const {
    return pack(static_cast<std::int64_t>(std::floor(x / cell_)),
                static_cast<std::int64_t>(std::floor(y / cell_)),
                static_cast<std::int64_t>(std::floor(z / cell_)));
  }
  const GrainTable& g_;
  double cell_ = 1e-9;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
};

}  // namespace

std::vector<std::uint8_t> moved_grains(const GrainTable& grains, const AvatarSet& avatars,
                                       const ReferenceModel& model, const FrameSampler& frame,
                                       const GreyLevels& levels,
                                       const NormalisationParameters& targets, double threshold,
                                       std::span<const std::size_t> candidates,
                                       std::span<const std::uint8_t> present,
                                       const MovedSearch& search) {
  std::vector<std::uint8_t> moved(candidates.size(), 0);
  if (candidates.empty())
    return moved;
  // Only the candidates' shapes are used; building all rows' is a cheap loop.
  const std::vector<GrainShape> shapes = make_grain_shapes(grains, avatars);
  const PresentGrains occupancy(grains, present);
  const double h = model.lattice.spacing;
  parallel::for_each(std::size_t{0}, candidates.size(), [&](std::size_t c) {
    const std::size_t r = candidates[c];
    const GrainShape& shape = shapes[r];
    // The template: points inside the grain and in a shell two voxels thick around it.
    std::vector<Eigen::Vector3d> points;
    std::vector<double> value;
    const double reach = shape.bounding_radius + 2 * h;
    const Eigen::Vector3d lo = shape.center - Eigen::Vector3d::Constant(reach);
    const auto n = static_cast<std::int64_t>(std::ceil(2 * reach / h)) + 1;
    for (std::int64_t k = 0; k < n; ++k)
      for (std::int64_t j = 0; j < n; ++j)
        for (std::int64_t i = 0; i < n; ++i) {
          const Eigen::Vector3d x = lo + h * Eigen::Vector3d(double(i), double(j), double(k));
          const double phi = shape.phi(x);
          if (phi < 2 * h) {
            points.push_back(x);
            value.push_back(std::clamp(0.5 - phi / h, 0.0, 1.0));
          }
        }
    // At most ~1,500 points, evenly thinned: enough for a correlation, and bounded cost.
    const std::size_t stride = std::max<std::size_t>(1, points.size() / 1500);
    std::vector<Eigen::Vector3d> p;
    std::vector<double> v;
    for (std::size_t q = 0; q < points.size(); q += stride) {
      p.push_back(points[q]);
      v.push_back(value[q]);
    }
    const auto correlation = [&](const Eigen::Vector3d& d) {
      double sf = 0, sv = 0, sff = 0, svv = 0, sfv = 0;
      std::size_t count = 0;
      for (std::size_t q = 0; q < p.size(); ++q) {
        const Eigen::Vector3d x = p[q] + d;
        const float f = frame.at(
            {static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z())});
        if (std::isnan(f))
          continue;
        sf += f, sv += v[q], sff += double(f) * f, svv += v[q] * v[q], sfv += double(f) * v[q];
        ++count;
      }
      if (count < p.size() / 2)
        return -1.0;
      const double nf = double(count);
      const double cov = sfv - sf * sv / nf, var_f = sff - sf * sf / nf, var_v = svv - sv * sv / nf;
      return var_f > 0 && var_v > 0 ? cov / std::sqrt(var_f * var_v) : -1.0;
    };
    const double max_shift = search.max_shift_radii * grains.equivalent_radius[r];
    Eigen::Vector3d best = Eigen::Vector3d::Zero();
    double best_c = -2;
    const auto steps = static_cast<std::int64_t>(std::floor(max_shift / (2 * h)));
    for (std::int64_t k = -steps; k <= steps; ++k)
      for (std::int64_t j = -steps; j <= steps; ++j)
        for (std::int64_t i = -steps; i <= steps; ++i) {
          const Eigen::Vector3d d = 2 * h * Eigen::Vector3d(double(i), double(j), double(k));
          if (d.norm() > max_shift)
            continue;
          const double cc = correlation(d);
          if (cc > best_c)
            best_c = cc, best = d;
        }
    const Eigen::Vector3d coarse = best;
    for (std::int64_t k = -1; k <= 1; ++k)
      for (std::int64_t j = -1; j <= 1; ++j)
        for (std::int64_t i = -1; i <= 1; ++i) {
          const Eigen::Vector3d d = coarse + h * Eigen::Vector3d(double(i), double(j), double(k));
          if ((i != 0 || j != 0 || k != 0) && d.norm() <= max_shift) {
            const double cc = correlation(d);
            if (cc > best_c)
              best_c = cc, best = d;
          }
        }
    if (best.norm() < search.min_shift_radii * grains.equivalent_radius[r] ||
        best_c < search.min_correlation)
      return;
    // Where it landed: bright, and not where grains still are.
    double sum = 0;
    std::size_t inside = 0, occupied = 0;
    for (std::size_t q = model.core_offset[r]; q < model.core_offset[r + 1]; ++q) {
      const auto x0 = model.point(model.core_points[q]);
      const Eigen::Vector3d x = Eigen::Vector3d(x0[0], x0[1], x0[2]) + best;
      const float f = frame.at(
          {static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z())});
      if (std::isnan(f))
        continue;
      sum += normalise_grey(f, levels, targets);
      ++inside;
      occupied += occupancy.occupied(x, r) ? 1 : 0;
    }
    if (inside > 0 && sum / double(inside) >= threshold &&
        double(occupied) <= search.max_occupied * double(inside))
      moved[c] = 1;
  });
  return moved;
}

}  // namespace burrow::track
