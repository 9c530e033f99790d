#pragma once
// One equilibrated state of the excavation simulation.

#include <cstdint>
#include <vector>

#include "burrow/model/types.h"

namespace burrow {

/// A grain–grain (or grain–wall) contact. A wall contact has `second` = wall_contact.
struct ContactRecord {
  static constexpr std::uint32_t wall_contact = 0xFFFFFFFFu;
  std::uint32_t first{0};   ///< GrainTable row
  std::uint32_t second{0};  ///< GrainTable row, or wall_contact
  Vec3 force{0, 0, 0};      ///< N, on `first`
  Vec3 branch{0, 0, 0};     ///< m, centroid of first → centroid of second
  Vec3 point{0, 0, 0};      ///< m, contact point
  friend bool operator==(const ContactRecord&, const ContactRecord&) = default;
};

/// A moisture bond (parallel bond) between two grains.
struct BondRecord {
  std::uint32_t first{0};
  std::uint32_t second{0};
  bool intact{true};
  Vec3 normal_force{0, 0, 0};  ///< N
  Vec3 shear_force{0, 0, 0};   ///< N
  Vec3 moment{0, 0, 0};        ///< N·m
  friend bool operator==(const BondRecord&, const BondRecord&) = default;
};

/// Structure of arrays over the grains present in this frame (`grain_rows` lists their
/// GrainTable rows); other arrays have one entry per present grain.
struct SimulationFrame {
  std::int32_t frame_index{0};
  std::vector<std::uint32_t> grain_rows;
  std::vector<Vec3> position;          ///< m, centre of mass
  std::vector<Quat> orientation;       ///< principal frame → world
  std::vector<Vec3> velocity;          ///< m/s
  std::vector<Vec3> angular_velocity;  ///< rad/s, world frame
  std::vector<ContactRecord> contacts;
  std::vector<BondRecord> bonds;
  double kinetic_energy{0};  ///< J
  /// max |net force| / mean contact force; from `simulate`, of the forces averaged over
  /// the last check's steps (StepStatistics::window_unbalanced_force_ratio)
  double unbalanced_force_ratio{0};
  std::int64_t steps{0};  ///< steps taken to reach this equilibrium
  double time_step{0};    ///< s

  friend bool operator==(const SimulationFrame&, const SimulationFrame&) = default;
};

}  // namespace burrow
