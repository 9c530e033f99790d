#pragma once
// Dense random packings of spheres in a frustum, the skeleton of the synthetic samples.

#include <cstdint>
#include <vector>

#include "burrow/model/project.h"
#include "burrow/progress.h"

namespace burrow::synth {

struct PackingResult {
  std::vector<Vec3> centers;  ///< m
  std::vector<double> radii;  ///< m, the final (possibly slightly shrunk) radii
  double solid_fraction = 0;  ///< Σ sphere volumes / fill volume
  double max_overlap = 0;     ///< largest pair overlap / smaller radius at the end
  int iterations = 0;
};

/// Packs spheres of the given radii (m) into the frustum `container`, below `fill_height`
/// (m above the bottom), without overlap.
///
/// Method (overlap relaxation with growth, after Jodrey & Tory and Lubachevsky–Stillinger):
/// centres start uniformly at random in the fill region with radii scaled by 0.5; each
/// iteration pushes every overlapping pair apart by half its overlap and every sphere out
/// of the walls, on a cell grid; the scale grows to 1 over the first 60 % of iterations
/// and the rest relaxes. If overlaps above `tolerance` (relative to the smaller radius)
/// remain, all radii are shrunk by 1 % and relaxation continues. Deterministic for `seed`.
[[nodiscard]] PackingResult pack_spheres(const Container& container, double fill_height,
                                         std::vector<double> radii, std::uint64_t seed,
                                         Progress progress = {}, double tolerance = 2e-3,
                                         int iterations = 1500);

/// Volume of the frustum below height h (m³).
[[nodiscard]] double frustum_volume(const Container& container, double h);
/// Radius of the container's wall at height z above the bottom (m).
[[nodiscard]] double frustum_radius(const Container& container, double z);

}  // namespace burrow::synth
