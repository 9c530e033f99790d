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

}  // namespace burrow
