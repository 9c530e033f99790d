#include "burrow/track/removal_detection.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "burrow/error.h"
#include "burrow/model/excavation.h"

namespace burrow::track {

namespace {

double median(std::vector<double> v) {
  if (v.empty())
    return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

std::vector<float> core_means(const ReferenceModel& model, const FrameSampler& frame) {
  const std::size_t grains = model.core_offset.size() - 1;
  std::vector<float> means(grains, std::numeric_limits<float>::quiet_NaN());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, grains, 256),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t r = range.begin(); r != range.end(); ++r) {
                        double sum = 0;
                        std::size_t inside = 0;
                        const std::size_t begin = model.core_offset[r],
                                          end = model.core_offset[r + 1];
                        for (std::size_t p = begin; p < end; ++p) {
                          const float g = frame.at(model.point(model.core_points[p]));
                          if (!std::isnan(g)) {
                            sum += g;
                            ++inside;
                          }
                        }
                        if (2 * inside >= end - begin && inside > 0)
                          means[r] = static_cast<float>(sum / double(inside));
                      }
                    });
  return means;
}

GreyLevels measure_grey_levels(const ReferenceModel& model, const FrameSampler& frame,
                               std::span<const float> core_mean, const std::string& frame_name) {
  std::vector<double> pore;
  pore.reserve(model.pore_points.size());
  for (const auto& x : model.pore_points)
    if (const float g = frame.at(x); !std::isnan(g))
      pore.push_back(g);
  std::vector<double> cores;
  for (const float m : core_mean)
    if (!std::isnan(m))
      cores.push_back(m);
  GreyLevels levels;
  levels.pore = median(std::move(pore));
  if (!cores.empty()) {
    std::vector<double> sorted = cores;
    std::sort(sorted.begin(), sorted.end());
    const double p90 = sorted[static_cast<std::size_t>(0.9 * double(sorted.size() - 1))];
    const double halfway = 0.5 * (levels.pore + p90);
    std::vector<double> bright;
    for (const double m : cores)
      if (m > halfway)
        bright.push_back(m);
    levels.solid = median(std::move(bright));
  }
  if (!std::isfinite(levels.pore) || !std::isfinite(levels.solid) ||
      !(levels.solid - levels.pore > 1e-6 * std::max(1.0, std::abs(levels.solid))))
    throw FileError("'" + frame_name + "': pore grey " + std::to_string(levels.pore) +
                    " and solid grey " + std::to_string(levels.solid) +
                    " where the reference has pores and grains; expected the grains brighter "
                    "than the pores (is it a frame of this sample?)");
  return levels;
}

double residual_misalignment_voxels(const ReferenceModel& model, const FrameSampler& frame,
                                    const GrainTable& grains, std::span<const std::uint8_t> present,
                                    std::size_t max_grains) {
  std::vector<std::size_t> candidates;
  for (std::size_t r = 0; r < grains.size(); ++r)
    if (present[r])
      candidates.push_back(r);
  if (candidates.empty())
    return std::numeric_limits<double>::quiet_NaN();
  const std::size_t stride =
      std::max<std::size_t>(1, candidates.size() / std::max<std::size_t>(1, max_grains));
  std::vector<std::size_t> chosen;
  for (std::size_t c = 0; c < candidates.size(); c += stride)
    chosen.push_back(candidates[c]);
  std::vector<double> shift2(chosen.size(), std::numeric_limits<double>::quiet_NaN());
  const Lattice& l = model.lattice;
  tbb::parallel_for(std::size_t{0}, chosen.size(), [&](std::size_t c) {
    const std::size_t r = chosen[c];
    const Vec3& centre = grains.centroid[r];
    const double reach = grains.radius[r] + 1.5 * l.spacing;
    std::vector<VoxelPoint> voxel;
    std::vector<double> solid;
    Index3 lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max<std::int64_t>(
          0, static_cast<std::int64_t>(std::floor((centre[a] - reach - l.origin[a]) / l.spacing)));
      hi[a] = std::min<std::int64_t>(
          l.dims[a] - 1,
          static_cast<std::int64_t>(std::ceil((centre[a] + reach - l.origin[a]) / l.spacing)));
    }
    for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t i = lo[0]; i <= hi[0]; ++i) {
          const auto p = static_cast<std::size_t>(i + l.dims[0] * (j + l.dims[1] * k));
          voxel.push_back(frame.voxel_of(l.point(i, j, k)));
          solid.push_back(model.solid(p));
        }
    // Unknowns: shift d (frame voxels), gain a, offset b of f(g + d) ≈ a s + b.
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (int iteration = 0; iteration < 6; ++iteration) {
      Eigen::Matrix<double, 5, 5> normal = Eigen::Matrix<double, 5, 5>::Zero();
      Eigen::Matrix<double, 5, 1> rhs = Eigen::Matrix<double, 5, 1>::Zero();
      std::size_t used = 0;
      for (std::size_t p = 0; p < voxel.size(); ++p) {
        const VoxelPoint g{voxel[p][0] + d[0], voxel[p][1] + d[1], voxel[p][2] + d[2]};
        const float f = frame.at_voxel(g);
        Eigen::Vector3d grad;
        bool ok = !std::isnan(f);
        for (int a = 0; a < 3 && ok; ++a) {
          VoxelPoint plus = g, minus = g;
          plus[a] += 0.5;
          minus[a] -= 0.5;
          const float fp = frame.at_voxel(plus), fm = frame.at_voxel(minus);
          ok = !std::isnan(fp) && !std::isnan(fm);
          grad[a] = double(fp) - double(fm);
        }
        if (!ok)
          continue;
        // Linearised in d around the current estimate; a and b enter linearly.
        Eigen::Matrix<double, 5, 1> row;
        row << grad, -solid[p], -1.0;
        normal += row * row.transpose();
        rhs -= row * double(f);
        ++used;
      }
      if (used < 64)
        return;
      // Solve for the update of d and the current a, b (with d fixed they are a linear fit).
      const Eigen::Matrix<double, 5, 1> x = normal.ldlt().solve(rhs);
      if (!x.allFinite())
        return;
      d += x.head<3>();
      if (d.norm() > 3)
        return;  // not converging to a small residual: leave this grain out
      if (x.head<3>().norm() < 1e-3)
        break;
    }
    shift2[c] = d.squaredNorm();
  });
  double sum = 0;
  std::size_t count = 0;
  for (const double s : shift2)
    if (!std::isnan(s)) {
      sum += s;
      ++count;
    }
  return count > 0 ? std::sqrt(sum / double(count)) : std::numeric_limits<double>::quiet_NaN();
}

std::vector<std::int32_t> removal_frames(std::span<const std::int32_t> frame_indices,
                                         const std::vector<std::vector<float>>& normalised,
                                         const RemovalParameters& parameters) {
  const std::size_t grains = normalised.empty() ? 0 : normalised.front().size();
  std::vector<std::int32_t> removal(grains, Excavation::never_removed);
  const auto gone = [&](std::size_t f, std::size_t r) {
    const float m = normalised[f][r];
    return !std::isnan(m) && m < parameters.grey_threshold;
  };
  for (std::size_t r = 0; r < grains; ++r)
    for (std::size_t f = 0; f < normalised.size(); ++f) {
      if (!gone(f, r))
        continue;
      if (parameters.confirm_next_frame) {
        // The next frame that imaged the grain must agree.
        std::size_t next = f + 1;
        while (next < normalised.size() && std::isnan(normalised[next][r]))
          ++next;
        if (next < normalised.size() && !gone(next, r))
          continue;
      }
      removal[r] = frame_indices[f];
      break;
    }
  return removal;
}

}  // namespace burrow::track
