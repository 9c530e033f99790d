#pragma once
// Sand-like grains for synthetic experiments: a packing of spheres turned into
// sub-angular, elongated, flattened grains that touch their neighbours without overlap.
//
// Each grain starts as an ellipsoid of the same volume as its packing sphere scaled by
// `inflation`, randomly oriented, with axis ratios of natural sand (elongation b/a and
// flatness c/b) and a low-order bumpy surface. It is then cut by
// - the radical (power) planes of its neighbours in the sphere packing: grains lie in
//   disjoint power cells, so they can touch but never overlap; and
// - a few random "fracture" planes that give flat facets and edges (sub-angular shape).

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "burrow/model/project.h"

namespace burrow::synth {

struct GrainShapeOptions {
  double inflation = 1.07;       ///< ellipsoid volume = (inflation · r)³ · 4π/3
  double elongation_min = 0.70;  ///< b / a
  double elongation_max = 0.92;
  double flatness_min = 0.72;  ///< c / b
  double flatness_max = 0.95;
  double bump_amplitude = 0.06;  ///< relative radius modulation
  int fracture_planes_min = 2;
  int fracture_planes_max = 5;
  double fracture_depth_min = 0.80;  ///< plane offset / support of the ellipsoid
  double fracture_depth_max = 0.95;
};

/// The grains of a sample, structure of arrays; planes are n·x ≤ offset in the world
/// frame, grain g owning planes[plane_offset[g] .. plane_offset[g+1]).
struct GranularSample {
  Container container;
  double fill_height = 0;                       ///< m above the container bottom: the sand surface
  std::vector<Vec3> center;                     ///< m
  std::vector<std::array<double, 9>> rotation;  ///< local → world, row-major
  std::vector<Vec3> semi_axes;                  ///< m, a ≥ b ≥ c
  std::vector<std::array<Vec3, 3>> bump_direction;
  std::vector<double> bump_amplitude;
  std::vector<double> bounding_radius;  ///< m, encloses the uncut grain
  std::vector<std::uint64_t> plane_offset{0};
  std::vector<std::array<double, 4>> planes;

  [[nodiscard]] std::size_t size() const { return center.size(); }
  /// Signed distance estimate to grain g's surface at world point x (m), negative
  /// inside: exact for the cutting planes, radial (an upper bound) for the ellipsoid.
  /// When the uncut grain is already `stop_above` or farther, that bound is returned
  /// without evaluating the planes.
  [[nodiscard]] double signed_distance(
      std::size_t g, const Vec3& x,
      double stop_above = std::numeric_limits<double>::infinity()) const;
};

/// Builds grains on a sphere packing (centres and radii in m). Deterministic for `seed`.
[[nodiscard]] GranularSample make_granular_sample(const Container& container, double fill_height,
                                                  std::span<const Vec3> centers,
                                                  std::span<const double> radii,
                                                  const GrainShapeOptions& options,
                                                  std::uint64_t seed);

}  // namespace burrow::synth
