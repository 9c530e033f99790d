#pragma once
// The mutable body state of an LS-DEM simulation, structure of arrays.

#include <cstdint>
#include <vector>

#include "burrow/model/types.h"

namespace burrow::dem {

/// Velocities are leapfrog half-step velocities once the simulation has stepped: after
/// step n the positions are at t_{n+1} and the velocities at t_{n+½}. A state built by
/// hand holds velocities at the same time as the positions; the first step then takes a
/// half kick (`synchronised` = true), which keeps the scheme second order from the start.
struct DemState {
  std::vector<Vec3> position;          ///< m, centre of mass
  std::vector<Quat> orientation;       ///< principal frame → world
  std::vector<Vec3> velocity;          ///< m/s
  std::vector<Vec3> angular_velocity;  ///< rad/s, in the body's principal frame
  std::vector<std::uint8_t> alive;     ///< 0: deleted (excavated); kept so indices stay stable
  std::vector<Vec3> external_force;    ///< N, world; applied every step (tests, loading)
  /// 0 awake; 1 asleep since the last step (its contacts are computed once more, at rest);
  /// 2 asleep (contacts with other sleeping bodies keep their last result). See SleepLaw.
  std::vector<std::uint8_t> sleep;
  std::vector<std::uint32_t> calm_steps;  ///< consecutive calm steps while awake
  bool synchronised = true;
  std::int64_t step = 0;
  double time = 0;  ///< s

  void resize(std::size_t bodies);
  [[nodiscard]] std::size_t size() const { return position.size(); }
  friend bool operator==(const DemState&, const DemState&) = default;
};

}  // namespace burrow::dem
