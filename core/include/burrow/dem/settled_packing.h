#pragma once
// A frustum of sand-like grains settled under gravity: the state the DEM benchmark times
// and the arching check digs into.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "burrow/dem/model.h"
#include "burrow/dem/simulation.h"
#include "burrow/dem/state.h"
#include "burrow/model/project.h"
#include "burrow/progress.h"

namespace burrow::dem {

struct SettledPackingOptions {
  std::size_t grains = 1000;
  std::size_t nodes = 500;   ///< surface nodes per grain
  int settle_steps = 16000;  ///< ¾ of them falling with α = 10/s, the rest at the paper's
  std::uint64_t seed = 1;
};

struct SettledPacking {
  DemModel model;  ///< paper material constants, bonds on, floor and frustum side walls
  /// The simulation after the settling steps (its state, candidate pairs, springs, bonds)
  std::unique_ptr<Simulation> simulation;
  Container container;
  std::vector<Vec3> class_axes;  ///< semi-axes of each shape (model.shape indexes them)
  double density = 0;            ///< kg/m³
  double seconds_building = 0, seconds_settling = 0;
};

/// Grains: ellipsoids with semi-axes r·(1, 0.9, 0.8), random orientations, on a dense
/// random packing of spheres of radius r (mean 1.15 mm, 6 % spread) in the paper's frustum
/// scaled to hold them; 16 distinct shapes, one per radius class (the level sets are
/// shared). Paper material constants; bonds on (stiffness for a 70 µm voxel) once the
/// grains have fallen. Under the paper's damping grains fall at only g/α = 0.1 m/s, so the
/// first three quarters of the settling steps run with α = 10/s. Deterministic for a seed,
/// whatever the thread count. Throws ParameterError for fewer than 2 grains or no nodes.
[[nodiscard]] SettledPacking settle_frustum_packing(const SettledPackingOptions& options,
                                                    Progress progress = {});

}  // namespace burrow::dem
