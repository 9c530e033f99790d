#pragma once
// Small value types shared by the data model. Units are SI (metres, kilograms, seconds,
// radians) unless a name says otherwise.

#include <array>
#include <cstdint>

namespace burrow {

using Vec3 = std::array<double, 3>;          ///< x, y, z; z is up (height in the container)
using Quat = std::array<double, 4>;          ///< unit quaternion w, x, y, z (body → world)
using Index3 = std::array<std::int64_t, 3>;  ///< voxel indices or counts, x fastest

/// A rigid transform x_world = R x + t, R given as a unit quaternion.
struct RigidTransform {
  Quat rotation{1, 0, 0, 0};
  Vec3 translation{0, 0, 0};
  friend bool operator==(const RigidTransform&, const RigidTransform&) = default;
};

/// `v` rotated by the unit quaternion `q` (v' = q v q*).
[[nodiscard]] inline Vec3 rotate(const Quat& q, const Vec3& v) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  // t = 2 (q_vec × v); v' = v + w t + q_vec × t
  const double tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]),
               tz = 2 * (x * v[1] - y * v[0]);
  return {v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz),
          v[2] + w * tz + (x * ty - y * tx)};
}
/// `v` rotated by the inverse of the unit quaternion `q`.
[[nodiscard]] inline Vec3 rotate_inverse(const Quat& q, const Vec3& v) {
  return rotate({q[0], -q[1], -q[2], -q[3]}, v);
}
/// t(x) = R x + translation.
[[nodiscard]] inline Vec3 transform_point(const RigidTransform& t, const Vec3& x) {
  const Vec3 r = rotate(t.rotation, x);
  return {r[0] + t.translation[0], r[1] + t.translation[1], r[2] + t.translation[2]};
}

}  // namespace burrow
