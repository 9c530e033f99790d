#pragma once
// The DEM throughput benchmark behind `burrow-cli bench dem` and bench_dem: a frustum
// packing of sand-like grains, settled under gravity, then a timed window of steps.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <utility>
#include <vector>

#include "burrow/progress.h"

namespace burrow::dem {

struct DemBenchmarkOptions {
  std::size_t grains = 1000;
  std::size_t nodes = 500;   ///< surface nodes per grain
  int threads = 0;           ///< 0: every core
  int settle_steps = 16000;  ///< steps before timing (¾ of them falling with α = 10/s)
  int timed_steps = 100;
  std::uint64_t seed = 1;
  /// After the timed window, time one more window on each of these thread counts.
  std::vector<int> also_threads;
  /// Non-empty: write the packing here (CSV, below) as it is after the timed windows, and
  /// time one more window from that state with what another code can reproduce — no bonds, the
  /// floor as the only wall — for a side-by-side run of another LS-DEM code on the same grains
  /// (tests/benchmarks/yade/, docs/performance.md).
  std::filesystem::path export_packing;
  /// After the timed window, time one more on the same packing with both-way node tests
  /// (ContactLaw::both_ways), from a fresh engine warmed up by `timed_steps` steps.
  bool both_ways = false;
};

struct DemBenchmarkResult {
  std::size_t grains = 0, nodes = 0;
  int threads = 0;
  double grain_steps_per_s = 0;
  double ns_per_node_test = 0;  ///< wall time of the timed window / node tests in it
  double node_tests_per_grain_step = 0;
  double contacts_per_grain = 0;  ///< grain–grain and grain–wall pairs touching, per grain
  /// Avatar (as if every grain had its own) + body state + candidate pairs and springs.
  double bytes_per_grain = 0;
  double time_step = 0;  ///< s
  double seconds_building = 0, seconds_settling = 0, seconds_timed = 0;
  std::vector<std::pair<int, double>> also_threads;  ///< thread count, grain-steps/s
  double both_ways_grain_steps_per_s = 0;            ///< with `both_ways`; 0 otherwise
  double both_ways_node_tests_per_grain_step = 0;
  /// With export_packing: the window without bonds or side wall (grain-steps/s), its
  /// node tests per grain-step, and the contacts per grain in it.
  double plain_grain_steps_per_s = 0;
  double plain_node_tests_per_grain_step = 0;
  double plain_contacts_per_grain = 0;
};

/// The packing of settle_frustum_packing, settled, then a timed window of steps (and one
/// more per entry of `also_threads`). Memory is reported as if each grain had its own
/// level set.
///
/// With `export_packing`, the packing file has comment lines (`#`) giving the model's
/// constants as `# key = value` in SI units (time_step, normal_stiffness and
/// shear_stiffness per node, friction, restitution, density, global_damping, gravity,
/// cells_per_radius, nodes, floor_z), then the header `grain,a,b,c,x,y,z,qw,qx,qy,qz` and
/// one row per grain: the ellipsoid's semi-axes along its own x, y, z (m), its centre (m)
/// and its orientation (unit quaternion, body → world); it is written atomically, and a
/// FileError names it when it cannot be.
[[nodiscard]] DemBenchmarkResult run_dem_benchmark(const DemBenchmarkOptions& options,
                                                   Progress progress = {});

}  // namespace burrow::dem
