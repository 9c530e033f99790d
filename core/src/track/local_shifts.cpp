#include "burrow/track/local_shifts.h"
#include "parallel.h"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace burrow::track {

std::vector<GrainShift> local_shifts(const ReferenceModel& model, const FrameSampler& frame,
                                     const GrainTable& grains,
                                     std::span<const std::uint8_t> present,
                                     std::size_t max_grains) {
  std::vector<std::size_t> candidates;
  for (std::size_t r = 0; r < grains.size(); ++r)
    if (present[r])
      candidates.push_back(r);
  if (candidates.empty())
    return {};
  const std::size_t stride =
      std::max<std::size_t>(1, candidates.size() / std::max<std::size_t>(1, max_grains));
  std::vector<std::size_t> chosen;
  for (std::size_t c = 0; c < candidates.size(); c += stride)
    chosen.push_back(candidates[c]);
  constexpr double not_matched = std::numeric_limits<double>::quiet_NaN();
  std::vector<Vec3> shift(chosen.size(), Vec3{not_matched, not_matched, not_matched});
  const Lattice& l = model.lattice;
  parallel::for_each(std::size_t{0}, chosen.size(), [&](std::size_t c) {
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
    shift[c] = {d[0], d[1], d[2]};
  });
  std::vector<GrainShift> out;
  for (std::size_t c = 0; c < chosen.size(); ++c)
    if (!std::isnan(shift[c][0]))
      out.push_back({chosen[c], shift[c]});
  return out;
}

double residual_misalignment_voxels(const ReferenceModel& model, const FrameSampler& frame,
                                    const GrainTable& grains, std::span<const std::uint8_t> present,
                                    std::size_t max_grains) {
  return rms_shift_voxels(local_shifts(model, frame, grains, present, max_grains));
}

double rms_shift_voxels(std::span<const GrainShift> shifts) {
  if (shifts.empty())
    return std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (const GrainShift& s : shifts)
    sum += s.shift_voxels[0] * s.shift_voxels[0] + s.shift_voxels[1] * s.shift_voxels[1] +
           s.shift_voxels[2] * s.shift_voxels[2];
  return std::sqrt(sum / double(shifts.size()));
}

namespace {

// Least-squares rotation and translation taking `from` onto `to` (Kabsch), weights 0 or 1.
RigidTransform kabsch(const std::vector<Eigen::Vector3d>& from,
                      const std::vector<Eigen::Vector3d>& to, const std::vector<char>& use) {
  Eigen::Vector3d mean_from = Eigen::Vector3d::Zero(), mean_to = Eigen::Vector3d::Zero();
  double n = 0;
  for (std::size_t i = 0; i < from.size(); ++i)
    if (use[i]) {
      mean_from += from[i];
      mean_to += to[i];
      n += 1;
    }
  mean_from /= n;
  mean_to /= n;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i)
    if (use[i])
      h += (from[i] - mean_from) * (to[i] - mean_to).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  const Eigen::Vector3d t = mean_to - r * mean_from;
  const Eigen::Quaterniond q(r);
  return {{q.w(), q.x(), q.y(), q.z()}, {t[0], t[1], t[2]}};
}

}  // namespace

RigidTransform fit_to_local_shifts(const FrameImage& image,
                                   const RigidTransform& frame_to_reference,
                                   const GrainTable& grains, std::span<const GrainShift> shifts) {
  if (shifts.size() < 6)
    return frame_to_reference;
  const FrameSampler sampler(image, frame_to_reference);
  // Where the frame shows each grain (frame metres) and where the reference has it.
  std::vector<Eigen::Vector3d> seen, centroid;
  for (const GrainShift& s : shifts) {
    const Vec3& c = grains.centroid[s.row];
    const VoxelPoint g = sampler.voxel_of(
        {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])});
    Eigen::Vector3d x;
    for (int a = 0; a < 3; ++a)
      x[a] = image.origin[a] + image.spacing * (g[a] + s.shift_voxels[a]);
    seen.push_back(x);
    centroid.emplace_back(c[0], c[1], c[2]);
  }
  std::vector<char> use(seen.size(), 1);
  RigidTransform fit = kabsch(seen, centroid, use);
  // Grains matched to a neighbour, or partly removed, sit far off the common motion.
  const auto residual = [&](const RigidTransform& t, std::size_t i) {
    const Eigen::Quaterniond q(t.rotation[0], t.rotation[1], t.rotation[2], t.rotation[3]);
    const Eigen::Vector3d mapped =
        q * seen[i] + Eigen::Vector3d(t.translation[0], t.translation[1], t.translation[2]);
    return (mapped - centroid[i]).norm();
  };
  std::vector<double> off(seen.size());
  for (std::size_t i = 0; i < seen.size(); ++i)
    off[i] = residual(fit, i);
  std::vector<double> sorted = off;
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2),
                   sorted.end());
  const double limit = std::max(3 * sorted[sorted.size() / 2], 0.5 * image.spacing);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < seen.size(); ++i)
    kept += (use[i] = off[i] <= limit ? 1 : 0);
  if (kept >= 6)
    fit = kabsch(seen, centroid, use);
  return fit;
}

}  // namespace burrow::track
