#pragma once
// An LS-DEM simulation: a DemModel, the changing DemState, and what the engine remembers
// between steps (candidate pairs with their per-node shear springs, bonds).
//
// One step (docs/algorithms.md "Simulation"):
// 1. broad phase, only when some body has moved more than half the Verlet skin since the
//    last one: bounding spheres in a uniform cell grid give the candidate pairs, sorted;
//    the shear history of pairs that stay candidates is carried over;
// 2. narrow phase over pairs, in parallel, each pair writing only its own result: the
//    master's nodes (the smaller grain's) in the slave's level set, per-node normal spring
//    and dashpot, per-node shear spring with history and Coulomb cap; likewise grain–wall;
// 3. bonds: created every `creation_interval_steps` between unbonded candidate pairs
//    closer than the gap, updated incrementally, broken by the stress criterion;
// 4. per body, in parallel, the results of its pairs, walls and bonds summed in a fixed
//    order, then the Caltech leapfrog for translation and the implicit-midpoint Euler
//    equations for rotation.
// Every sum has a fixed order that does not depend on how work is split, so trajectories
// are bit-identical for any thread count.

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <span>

#include "burrow/dem/model.h"
#include "burrow/dem/state.h"
#include "burrow/model/simulation_frame.h"

namespace burrow::dem {

/// Energies at the start of the last step (positions at t_n, velocities averaged to t_n).
struct Energies {
  double translational = 0;  ///< J
  double rotational = 0;     ///< J
  double gravitational = 0;  ///< J, m g·x summed (relative to the origin)
  double elastic = 0;        ///< J, stored in node springs (normal and shear) and bonds
  [[nodiscard]] double kinetic() const { return translational + rotational; }
  [[nodiscard]] double total() const { return kinetic() + gravitational + elastic; }
};

struct StepStatistics {
  std::size_t candidate_pairs = 0;
  std::size_t contacts = 0;       ///< pairs (and grain–wall) with at least one node in contact
  std::size_t node_contacts = 0;  ///< nodes in contact
  std::size_t largest_contact_nodes = 0;  ///< the most nodes touching in one contact
  /// The largest over the contacts of dt √(N kn / m_eff) / dashpot_stability_limit(ζ), N the
  /// contact's touching nodes: above 1 some contact, taken as one spring of N nodes with
  /// the pair's dashpot, is integrated unstably (a face contact too large for the step).
  double contact_step_ratio = 0;
  /// Master nodes inside a slave's bounding sphere, sampled in its level set.
  std::uint64_t node_tests = 0;
  std::size_t intact_bonds = 0;
  std::size_t broken_bonds = 0;
  std::size_t broad_phase_rebuilds = 0;  ///< since construction
  /// Grain pairs whose node list (DemModel::node_skin) was made again in the step, and the
  /// nodes in all the lists.
  std::size_t node_list_rebuilds = 0;
  std::uint64_t listed_nodes = 0;
  /// max |contact + bond + gravity + external force| / mean contact force magnitude
  double unbalanced_force_ratio = 0;
  /// The same ratio for the forces averaged over the steps since `restart_force_window`:
  /// max |mean unbalanced force| / mean contact force magnitude. A grain that chatters
  /// between two contact states around a rest (a node on a level-set cell face, where
  /// the interpolated normal jumps) is balanced on average, not at every step.
  double window_unbalanced_force_ratio = 0;
  std::size_t sleeping_bodies = 0;  ///< alive bodies asleep after the step (SleepLaw)
  /// Numerical health after the step: the first body (index) whose position, velocity or
  /// orientation is not finite, or `no_body` when every one is.
  std::uint32_t non_finite_body = no_body;
  /// The deepest node penetration of any contact in the step (m).
  double deepest_overlap = 0;
  /// The deepest over the steps since `restart_force_window`, and its bodies (`second` is
  /// `no_body` for a wall): a blow-up can part two grains within a few steps.
  double window_deepest_overlap = 0;
  std::uint32_t deepest_overlap_first = no_body, deepest_overlap_second = no_body;
  static constexpr std::uint32_t no_body = 0xffffffffu;
};

class Simulation {
 public:
  /// Validates the model (ParameterError) and takes the initial state.
  Simulation(DemModel model, DemState initial);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;

  /// Advances `steps` time steps. Uses the TBB arena it is called in, so the caller picks
  /// the thread count (tbb::task_arena).
  void step(std::int64_t steps = 1);

  /// Deletes bodies (an excavation): they stop interacting at once; their bonds go too.
  void remove_bodies(std::span<const std::uint32_t> bodies);

  /// Starts a new window for `StepStatistics::window_unbalanced_force_ratio` and
  /// `window_deepest_overlap`.
  void restart_force_window();

  /// Switches between FIRE relaxation (the model's FireLaw; ParameterError when the model
  /// has none) and the damped dynamics, from a fresh FIRE start either way. A model with
  /// FIRE enabled starts relaxing.
  void set_fire_active(bool active);
  [[nodiscard]] bool fire_active() const;
  /// The size of the last step taken (s): FIRE's own while it relaxes, else the model's.
  [[nodiscard]] double step_size() const;

  [[nodiscard]] const DemModel& model() const;
  [[nodiscard]] const DemState& state() const;
  [[nodiscard]] const Energies& energies() const;
  [[nodiscard]] const StepStatistics& statistics() const;
  /// Net contact + bond force on each body in the last step (N, world).
  [[nodiscard]] std::span<const Vec3> contact_forces() const;

  /// The present state as a frame record: alive bodies, their poses and velocities
  /// (angular velocity in the world frame), one ContactRecord per touching pair or
  /// grain–wall pair (force on `first`, force-weighted mean node point, branch vector),
  /// and the bonds.
  [[nodiscard]] SimulationFrame frame(std::int32_t frame_index) const;

  /// Everything the engine needs to continue exactly: state, candidate pairs with their
  /// springs, bonds, broad-phase reference positions. Binary, versioned, little-endian.
  void save(std::ostream& out) const;
  /// Restores a saved engine onto `model` (the same model it was saved from: the body
  /// count is checked); continuing it gives the same trajectory as never stopping.
  /// Throws FileError when the stream is truncated or not a checkpoint.
  [[nodiscard]] static Simulation load(DemModel model, std::istream& in);

 private:
  struct Impl;
  explicit Simulation(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace burrow::dem
