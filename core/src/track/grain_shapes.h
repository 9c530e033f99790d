#pragma once
// Private to core/src/track: each grain's signed distance at world points, from its
// avatar's level set or, without one, its equivalent sphere.

#include <Eigen/Dense>
#include <algorithm>
#include <cstddef>
#include <unordered_map>
#include <vector>

#include "burrow/model/avatar.h"
#include "burrow/model/grain_table.h"

namespace burrow::track {

// One grain's signed distance at a world point: its avatar's level set (trilinear), or
// the equivalent sphere where it has none.
struct GrainShape {
  Eigen::Vector3d center;
  Eigen::Matrix3d to_body;  // world → principal frame
  double bounding_radius = 0;
  const AvatarSet* avatars = nullptr;
  std::size_t avatar = 0;
  double sphere_radius = 0;  // used when avatars == nullptr

  [[nodiscard]] double phi(const Eigen::Vector3d& x) const {
    if (avatars == nullptr)
      return (x - center).norm() - sphere_radius;
    const Eigen::Vector3d p = to_body * (x - center);
    const Index3& n = avatars->grid_dims[avatar];
    const double h = avatars->grid_spacing[avatar];
    const Vec3& o = avatars->grid_origin[avatar];
    const double gx = (p.x() - o[0]) / h, gy = (p.y() - o[1]) / h, gz = (p.z() - o[2]) / h;
    // Outside its grid a point is outside the grain (the grid has a margin around the
    // surface): a positive lower bound of the distance, at least one cell.
    if (!(gx >= 0 && gy >= 0 && gz >= 0 && gx <= double(n[0] - 1) && gy <= double(n[1] - 1) &&
          gz <= double(n[2] - 1)))
      return std::max((x - center).norm() - bounding_radius, h);
    const auto i = std::min<std::int64_t>(static_cast<std::int64_t>(gx), n[0] - 2);
    const auto j = std::min<std::int64_t>(static_cast<std::int64_t>(gy), n[1] - 2);
    const auto k = std::min<std::int64_t>(static_cast<std::int64_t>(gz), n[2] - 2);
    const double fx = gx - double(i), fy = gy - double(j), fz = gz - double(k);
    const float* v = avatars->phi.data() + avatars->phi_offset[avatar] +
                     static_cast<std::size_t>(i + n[0] * (j + n[1] * k));
    const std::int64_t sy = n[0], sz = n[0] * n[1];
    const double c00 = v[0] + fx * (v[1] - v[0]);
    const double c10 = v[sy] + fx * (v[sy + 1] - v[sy]);
    const double c01 = v[sz] + fx * (v[sz + 1] - v[sz]);
    const double c11 = v[sy + sz] + fx * (v[sy + sz + 1] - v[sy + sz]);
    const double c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
    return c0 + fz * (c1 - c0);
  }
};

/// One shape per grain row; `as_spheres` (optional) counts the rows without an avatar.
inline std::vector<GrainShape> make_grain_shapes(const GrainTable& grains, const AvatarSet& avatars,
                                                 std::size_t* as_spheres = nullptr) {
  std::unordered_map<std::uint32_t, std::size_t> avatar_of;
  for (std::size_t a = 0; a < avatars.size(); ++a)
    avatar_of.emplace(avatars.grain_id[a], a);
  std::vector<GrainShape> shapes(grains.size());
  std::size_t spheres = 0;
  for (std::size_t r = 0; r < grains.size(); ++r) {
    GrainShape& s = shapes[r];
    if (const auto it = avatar_of.find(grains.id[r]); it != avatar_of.end()) {
      const std::size_t a = it->second;
      const Quat& q = avatars.orientation[a];
      s.avatars = &avatars;
      s.avatar = a;
      s.center = {avatars.center_of_mass[a][0], avatars.center_of_mass[a][1],
                  avatars.center_of_mass[a][2]};
      s.to_body =
          Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix().transpose();
      s.bounding_radius = avatars.bounding_radius[a];
    } else {
      ++spheres;
      s.center = {grains.centroid[r][0], grains.centroid[r][1], grains.centroid[r][2]};
      s.sphere_radius = grains.equivalent_radius[r];
      s.bounding_radius = grains.equivalent_radius[r];
    }
  }
  if (as_spheres != nullptr)
    *as_spheres = spheres;
  return shapes;
}

}  // namespace burrow::track
