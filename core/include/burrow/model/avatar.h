#pragma once
// Level-set avatars of grains: signed distance on a local grid, surface nodes and mass
// properties, for every grain at once, stored as concatenated arrays with offsets.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "burrow/model/large_array.h"
#include "burrow/model/types.h"

namespace burrow {

/// A read-only view of one grain's avatar inside an AvatarSet.
struct AvatarView {
  std::uint32_t grain_id;
  Index3 grid_dims;            ///< level-set samples along x, y, z of the principal frame
  double grid_spacing;         ///< m
  Vec3 grid_origin;            ///< position of sample (0,0,0) in the principal frame (m)
  std::span<const float> phi;  ///< signed distance (m), negative inside, x fastest
  std::span<const std::array<float, 3>> nodes;  ///< surface nodes in the principal frame (m)
  double mass;                                  ///< kg
  Vec3 center_of_mass;                          ///< m, world
  Vec3 principal_inertia;                       ///< kg·m²
  Quat orientation;                             ///< principal frame → world
  double bounding_radius;  ///< largest node distance from the centre of mass (m)
};

/// Avatars of many grains. Per-grain arrays have `size()` entries; `phi` and `nodes` are
/// concatenated, grain a owning phi[phi_offset[a] .. phi_offset[a+1]) and likewise for
/// nodes, so that 60,000 grains are a handful of arrays rather than 60,000 allocations.
struct AvatarSet {
  std::vector<std::uint32_t> grain_id;
  std::vector<Index3> grid_dims;
  std::vector<double> grid_spacing;           ///< m
  std::vector<Vec3> grid_origin;              ///< m, principal frame
  std::vector<std::uint64_t> phi_offset{0};   ///< size()+1 entries
  LargeVector<float> phi;                     ///< m
  std::vector<std::uint64_t> node_offset{0};  ///< size()+1 entries
  LargeVector<std::array<float, 3>> nodes;    ///< m, principal frame
  std::vector<double> mass;                   ///< kg
  std::vector<Vec3> center_of_mass;           ///< m
  std::vector<Vec3> principal_inertia;        ///< kg·m²
  std::vector<Quat> orientation;
  std::vector<double> bounding_radius;  ///< m

  [[nodiscard]] std::size_t size() const { return grain_id.size(); }
  [[nodiscard]] AvatarView view(std::size_t a) const;

  /// Appends one avatar; `phi` must have grid_dims[0]*[1]*[2] samples.
  void append(std::uint32_t id, Index3 dims, double spacing, Vec3 origin,
              std::span<const float> phi_values, std::span<const std::array<float, 3>> node_values,
              double grain_mass, Vec3 com, Vec3 inertia, Quat rotation);

  /// Checks offsets, lengths and grid sizes; false when anything disagrees.
  [[nodiscard]] bool consistent() const;

  friend bool operator==(const AvatarSet&, const AvatarSet&) = default;
};

}  // namespace burrow
