#pragma once
// The SI's first validation (notes/science.md §4 (a)): a pile made by letting grains fall
// from a narrow column onto a flat plate, run to rest in LS-DEM, and its angle of repose
// measured with analysis::measure_angle_of_repose. The result is a project of its own (the
// grains, their avatars and the pile as a simulation frame), which `burrow-cli render
// --movie repose` draws.

#include <cstdint>

#include "burrow/analysis/angle_of_repose.h"
#include "burrow/dem/model.h"
#include "burrow/model/project.h"
#include "burrow/params/parameters.h"
#include "burrow/progress.h"

namespace burrow::dem {

struct PileOptions {
  std::size_t grains = 300;
  std::uint64_t seed = 1;
  double grain_diameter_mm = 2.3;  ///< volume-equivalent, mean
  double size_spread = 0.06;       ///< relative standard deviation of the diameter
  /// Semi-axes b/a and c/a of the ellipsoidal grains (a sand-like 1 : 0.85 : 0.7).
  double middle_to_long = 0.85, short_to_long = 0.7;
  std::size_t nodes = 250;  ///< surface nodes per grain
  /// Radius of the column the grains fall from, in grain diameters.
  double column_radius_diameters = 4;
  bool cohesion = false;  ///< moisture bonds (bonds.*) on; the SI's piles are dry
  /// > 0: pour into a vertical cylinder of this radius (a silo; the column is no wider)
  /// instead of onto an open plate.
  double container_radius_mm = 0;
  /// Global damping (1/s) while the grains fall (run_pile); 0 keeps dem.global_damping.
  double fall_damping = 30;
  std::int64_t max_steps = 600'000;
  std::int64_t check_interval_steps = 200;
  int threads = 0;  ///< 0: every core; results do not depend on it
};

struct PileResult {
  Project project;  ///< grains + avatars at rest, and the pile as simulation frame 0
  analysis::ReposeMeasurement measurement;
  std::int64_t steps = 0;
  bool converged = false;               ///< kinetic energy and unbalanced force below the criteria
  double kinetic_energy = 0;            ///< J, at the end
  double kinetic_energy_threshold = 0;  ///< J: the paper's criterion with ℓ = 70 µm
  double unbalanced_force_ratio = 0;
  double time_step = 0;  ///< s
  double seconds = 0;
};

/// The paper's laws for grains without a scan (dem.*, and bonds.* when `cohesion`, with
/// the 70 µm reference voxel for the bond stiffness), the Verlet skin and the time step,
/// set on `model` (whose bodies must be added).
void apply_free_grain_laws(DemModel& model, const Parameters& parameters, bool cohesion,
                           double grain_diameter);

/// Builds the column (ellipsoids on a jittered lattice, lying flat with random headings,
/// at rest), pours it onto the plate at z = 0 — with `fall_damping` for the fall, then the
/// project's damping — under the project's contact law and time step (`parameters.dem`; bonds from
/// `parameters.bonds` when `cohesion`), until rest or `max_steps`, and measures the pile.
/// Deterministic for the options and parameters. Reports progress (step, kinetic energy);
/// cancellable. Throws ParameterError for grains < 20, a non-positive size or node count, or a law
/// that is not physical.
[[nodiscard]] PileResult run_pile(const Parameters& parameters, const PileOptions& options,
                                  Progress progress = {});

}  // namespace burrow::dem
