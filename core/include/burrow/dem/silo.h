#pragma once
// The SI's second validation (notes/science.md §4 (b), after Espinoza & Santamarina,
// Granular Matter 12, 2010): grains settled in a silo, then its floor opened by holes of
// increasing size; dry grains discharge through holes a few grains wide, cohesive ones
// arch over them and fall only through larger ones.

#include <cstddef>
#include <vector>

#include "burrow/dem/pile.h"
#include "burrow/params/parameters.h"
#include "burrow/progress.h"

namespace burrow::dem {

struct SiloOptions {
  /// The fill: grains poured into the silo (PileOptions; container_radius_mm is set from
  /// silo_radius_mm, and `fill.cohesion` decides whether the grains are moist).
  PileOptions fill;
  double silo_radius_mm = 8;
  std::vector<double> hole_diameters_mm{2.3, 4.6, 6.9, 9.2};
  double discharge_time_s = 0.3;  ///< simulated time the hole is open
};

struct SiloRun {
  double hole_diameter_mm = 0;
  std::size_t discharged = 0;  ///< grains that fell more than two diameters below the floor
  double fraction = 0;         ///< discharged / grains
  /// Discharge stopped with grains left: nothing fell in the last 40 % of the time.
  bool arrested = false;
  std::int64_t steps = 0;
};

struct SiloResult {
  std::size_t grains = 0;
  bool cohesion = false;
  bool filled_at_rest = false;
  std::vector<SiloRun> runs;  ///< one per hole, in the order given
  double seconds = 0;
};

/// Fills the silo once (run_pile into a cylinder on a solid floor), then for each hole
/// starts from that fill with the floor replaced by one with a central hole and runs for
/// `discharge_time_s`, deleting grains as they fall through. Deterministic. Throws
/// ParameterError for no hole, a hole ≤ 0 or wider than the silo, or a bad time.
[[nodiscard]] SiloResult run_silo(const Parameters& parameters, const SiloOptions& options,
                                  Progress progress = {});

}  // namespace burrow::dem
