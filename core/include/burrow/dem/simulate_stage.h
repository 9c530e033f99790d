#pragma once
// Stage 4: the ants' excavation re-run in LS-DEM (notes/science.md §4): equilibrate the
// reference packing, then for each frame delete the grains removed since and equilibrate
// again, recording every equilibrium (`burrow-cli simulate`).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "burrow/dem/model.h"
#include "burrow/dem/state.h"
#include "burrow/model/project.h"
#include "burrow/progress.h"

namespace burrow::dem {

/// The project's grains as a simulation. Bodies are the rows that have an avatar and are
/// not flagged non-physical, in row order; each keeps its own (possibly contracted) shape.
struct ProjectModel {
  DemModel model;
  DemState state;
  std::vector<std::uint32_t> body_of_row;  ///< per GrainTable row; UINT32_MAX: not simulated
  std::size_t dropped_non_physical = 0;
  std::size_t without_avatar = 0;
  std::size_t contracted = 0;           ///< grains shrunk to remove initial overlaps
  double worst_overlap_before = 0;      ///< m
  double worst_overlap_after = 0;       ///< m
  double length_unit = 0;               ///< m: the reference voxel, for the paper's criteria
  double kinetic_energy_threshold = 0;  ///< J
};

/// Builds the model from the project's avatars, container and `parameters` (dem.*,
/// bonds.*, avatar.max_initial_overlap_fraction). Throws ParameterError when the project
/// has no avatars, no reference scan voxel size, or a law or step is not physical.
[[nodiscard]] ProjectModel make_project_model(const Project& project, const Parameters& parameters);

/// The sleeping law of `dem.sleep_velocity` and `dem.sleep_steps`, its force thresholds a
/// quarter (sleep) and a half (wake) of `dem.unbalanced_force_tolerance`: below the
/// equilibrium tolerance, so that a sleeping grain never holds a frame back from
/// equilibrium, and apart, so that grains do not flicker.
[[nodiscard]] SleepLaw sleep_law(const DemParameters& dem);

/// The contact law of dem.* (kn, ks = kn × ratio, μ, e, the node cap, the stable contact
/// size, both-way tests): what `simulate` and the production verification cases use.
[[nodiscard]] ContactLaw contact_law(const DemParameters& dem);

struct SimulateOptions {
  /// Frames to run, as indices into [0] + the excavation's frame indices: frame 0 is the
  /// reference packing. last < 0: through the last frame.
  std::int32_t first_frame = 0, last_frame = -1;
  /// Where the run keeps its checkpoint; empty: no checkpoint. A checkpoint there of the
  /// same project and parameters is resumed. Each finished frame goes into a file of its
  /// own beside it (checkpoint_frame_path), written once; remove_checkpoint deletes them
  /// all.
  std::filesystem::path checkpoint;
  double checkpoint_interval_s = 60;        ///< wall-clock seconds between checkpoints mid-frame
  std::int64_t check_interval_steps = 100;  ///< steps between equilibrium checks
  int threads = 0;  ///< worker threads (0: every core); the results do not depend on it
  /// Stop after this many steps in total (tests of resumption; 0: no limit). Throws
  /// Cancelled after writing a checkpoint, as an interrupted run would.
  std::int64_t stop_after_steps = 0;
  /// Called on the simulating thread about every `snapshot_interval_s` of wall-clock time
  /// with the state at that step as a SimulationFrame (poses, contacts with forces, kinetic
  /// energy, `steps` so far in that frame): what the app's live view draws. It must only
  /// hand the snapshot over (copy it under a short lock); it does not change the run, whose
  /// results stay those of a run without it. Empty: no snapshots.
  std::function<void(SimulationFrame&&)> on_snapshot;
  double snapshot_interval_s = 0.5;
};

struct SimulatedFrame {
  std::int32_t frame_index = 0;
  std::size_t removed = 0;  ///< grains deleted at the start of this frame
  std::int64_t steps = 0;
  double kinetic_energy = 0;          ///< J
  double unbalanced_force_ratio = 0;  ///< windowed, as the equilibrium is judged
  bool converged = false;
  double seconds = 0;
  /// The most nodes touching in one contact, and the largest contact_step_ratio
  /// (StepStatistics), over the frame's equilibrium checks.
  std::size_t largest_contact_nodes = 0;
  double contact_step_ratio = 0;
};

struct SimulateResult {
  std::vector<SimulationFrame> frames;
  std::vector<SimulatedFrame> report;
  std::size_t bodies = 0;
  std::size_t dropped_non_physical = 0, without_avatar = 0, contracted = 0;
  double worst_overlap_before = 0, worst_overlap_after = 0;  ///< m
  double time_step = 0;                                      ///< s
  double kinetic_energy_threshold = 0;                       ///< J
  bool resumed = false;
  std::int64_t total_steps = 0;
  /// The relaxed start (run with bonds only): steps to bring frame 0 to rest without bonds
  /// (not in `total_steps`), the deepest overlap it left (m), whether it came to rest
  /// within dem.max_steps_per_frame, and the bonds made on the relaxed packing.
  std::int64_t relaxation_steps = 0;
  double relaxed_overlap = 0;
  bool relaxation_converged = true;
  std::uint64_t bonds_created = 0;
};

/// Runs the excavation protocol. Long: reports progress (frame, step, kinetic energy,
/// unbalanced force) and checks for cancellation every `check_interval_steps`; with a
/// checkpoint path it saves there every `checkpoint_interval_s` and after each frame, and
/// a rerun resumes from it, giving the same frames as an uninterrupted run (same thread
/// count). The project is not modified.
[[nodiscard]] SimulateResult run_simulate_stage(const Project& project,
                                                const Parameters& parameters,
                                                const SimulateOptions& options,
                                                Progress progress = {});

/// The file beside `checkpoint` that holds finished frame `cursor` (0: the reference
/// packing): `CHECKPOINT.frame-NNNN`.
[[nodiscard]] std::filesystem::path checkpoint_frame_path(const std::filesystem::path& checkpoint,
                                                          std::size_t cursor);

/// Deletes a checkpoint and its frame files; what is not there is not an error.
void remove_checkpoint(const std::filesystem::path& checkpoint);

/// Stores the frames (replacing earlier ones) and the stage's provenance.
void apply_simulate_result(Project& project, SimulateResult result, const Parameters& parameters);

}  // namespace burrow::dem
