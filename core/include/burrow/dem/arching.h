#pragma once
// The paper's key finding checked on a synthetic excavation (notes/science.md §5): dig a
// tunnel frame by frame into a settled packing, re-run each frame to equilibrium, and
// compare the contact forces on the grains lining the tunnel with those far from it at the
// same depth (`burrow-cli arching`).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "burrow/analysis/tunnel_forces.h"
#include "burrow/dem/simulate_stage.h"
#include "burrow/model/project.h"
#include "burrow/params/parameters.h"
#include "burrow/progress.h"

namespace burrow::dem {

struct ArchingOptions {
  std::size_t grains = 2000;
  std::size_t nodes = 250;   ///< surface nodes per grain
  int settle_steps = 16000;  ///< of the packing (settle_frustum_packing)
  std::uint64_t seed = 1;
  int frames = 3;                    ///< excavation frames after the settled frame 0
  double tunnel_radius = 2.8e-3;     ///< m: grains with centres this close are dug out
  double digging_angle_deg = 35;     ///< below the horizontal
  double depth_fraction = 0.6;       ///< the tunnel ends this far down the sand's height
  double surface_distance = 2.8e-3;  ///< m: kept grains this close to a dug one line it
  double far_distance = 10e-3;       ///< m: grains this far from every dug one are far
  int threads = 0;                   ///< 0: every core
};

struct ArchingResult {
  Project project;  ///< the packing, the excavation and every equilibrated frame
  SimulateResult simulation;
  std::vector<analysis::TunnelForceFrame> forces;
  double sand_height = 0;  ///< m above the floor
  double seconds_settling = 0;
};

/// Settles a frustum packing of `grains` ellipsoids (the DEM benchmark's), makes it a
/// project (one avatar per grain at its settled pose; a 70 µm reference voxel for the
/// paper's criteria), digs a straight tunnel from the sand's surface near the axis down at
/// `digging_angle_deg` to `depth_fraction` of the sand's height — the grains within
/// `tunnel_radius` of its first k/frames in frame k — runs the excavation protocol with
/// `parameters` (dem.*, bonds.*), and measures analysis::tunnel_forces per frame. Long:
/// progress and cancellation as the simulate stage. Deterministic for a seed, whatever
/// the thread count. Throws ParameterError for fewer than 1 frame, a non-positive radius,
/// an angle outside (0, 90] or a depth fraction outside (0, 1).
[[nodiscard]] ArchingResult run_arching_check(const ArchingOptions& options,
                                              const Parameters& parameters, Progress progress = {});

}  // namespace burrow::dem
