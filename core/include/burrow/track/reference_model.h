#pragma once
// The reference scan as its grains describe it, on a lattice of the low-resolution
// frames' voxel size: what removal detection compares every frame with
// (docs/algorithms.md "Removal detection").

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "burrow/model/avatar.h"
#include "burrow/model/grain_table.h"
#include "burrow/model/project.h"
#include "burrow/model/types.h"
#include "burrow/progress.h"

namespace burrow::track {

/// Regular points (i, j, k) at origin + (i, j, k) · spacing (m, reference-scan world
/// frame), x fastest.
struct Lattice {
  Index3 dims{0, 0, 0};
  double spacing = 0;  ///< m
  Vec3 origin{};       ///< m
  [[nodiscard]] std::int64_t count() const { return dims[0] * dims[1] * dims[2]; }
  [[nodiscard]] std::array<float, 3> point(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return {static_cast<float>(origin[0] + double(i) * spacing),
            static_cast<float>(origin[1] + double(j) * spacing),
            static_cast<float>(origin[2] + double(k) * spacing)};
  }
};

struct ReferenceModel {
  Lattice lattice;
  /// Per lattice point: signed distance (m) to the nearest grain's surface, negative
  /// inside a grain, clamped above at `near_distance`.
  std::vector<float> nearest_phi;
  double near_distance = 0;  ///< m
  /// Lattice indices (i, j, k), packed: 6 bytes where a world point would take 12, which
  /// at 60,000 grains of 1,400 core points each is half a gigabyte saved.
  using PackedPoint = std::array<std::uint16_t, 3>;
  /// Per grain row r: the lattice points of its core (the grain eroded by the core
  /// erosion), in core_points[core_offset[r] .. core_offset[r + 1]).
  std::vector<std::uint64_t> core_offset{0};
  std::vector<PackedPoint> core_points;
  [[nodiscard]] std::array<float, 3> point(const PackedPoint& p) const {
    return lattice.point(p[0], p[1], p[2]);
  }
  /// Lattice points in the pores: at least 1.5 spacings outside every grain and within
  /// near_distance of one (and inside the container when it is known), thinned evenly.
  std::vector<std::array<float, 3>> pore_points;
  std::size_t grains_as_spheres = 0;      ///< grains without an avatar: their equivalent sphere
  std::size_t grains_with_thin_core = 0;  ///< too small to erode fully: a thinner core used

  /// Solid fraction 0..1 the model predicts at lattice point p (partial volume of one
  /// spacing across the surface).
  [[nodiscard]] float solid(std::size_t p) const {
    const float s = 0.5f - nearest_phi[p] / static_cast<float>(lattice.spacing);
    return s < 0 ? 0.0f : (s > 1 ? 1.0f : s);
  }
};

struct ReferenceOptions {
  double spacing = 0;       ///< m: the frames' voxel size
  double core_erosion = 0;  ///< m: how far inside the surface a grain's core starts
  /// m: lattice points this close to a grain are "in the sample" (0: the median
  /// equivalent radius).
  double near_distance = 0;
  std::size_t max_pore_points = 200'000;
  /// When defined, pore points are kept only inside it (shrunk by one spacing).
  Container container;
};

/// Renders the grains (their avatars, or their equivalent spheres where a grain has
/// none) onto a lattice that covers them with a margin, and collects their cores and
/// the pore points. Parallel over grains; the result does not depend on the thread
/// count. Throws ParameterError for a non-positive spacing or an empty table.
[[nodiscard]] ReferenceModel build_reference_model(const GrainTable& grains,
                                                   const AvatarSet& avatars,
                                                   const ReferenceOptions& options,
                                                   Progress progress = {});

}  // namespace burrow::track
