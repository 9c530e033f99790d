#pragma once
// One row per grain of the reference scan, stored as structure of arrays.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "burrow/model/types.h"

namespace burrow {

/// Bit flags of a grain (GrainTable::flags).
enum GrainFlag : std::uint32_t {
  grain_cut_by_top = 1u << 0,     ///< touches the top of the imaged region
  grain_cut_by_bottom = 1u << 1,  ///< touches the bottom of the imaged region
  grain_touches_container = 1u << 2,
  grain_non_physical = 1u << 3,  ///< kept out of the simulation
  grain_contracted = 1u << 4,    ///< shrunk to remove initial overlap
};

/// Every array has `size()` entries (or 3 × / 4 × / 6 × as noted by the element type).
/// Row r describes the grain whose label in the segmentation is `id[r]`.
struct GrainTable {
  std::vector<std::uint32_t> id;          ///< segmentation label, > 0, unique
  std::vector<std::int64_t> voxel_count;  ///< voxels in the reference scan
  std::vector<double> volume;             ///< m³
  std::vector<Vec3> centroid;             ///< m, reference-scan world frame
  std::vector<Vec3> principal_inertia;    ///< kg·m², ascending
  std::vector<Quat> orientation;          ///< principal frame → world
  std::vector<double> radius;             ///< max distance centroid → surface (m), the paper's
  std::vector<double> equivalent_radius;  ///< radius of the sphere of equal volume (m)
  std::vector<std::array<std::int64_t, 6>>
      bounding_box;                  ///< voxel min x,y,z, max x,y,z (inclusive)
  std::vector<std::uint32_t> flags;  ///< GrainFlag bits
  std::vector<double> surface_area;  ///< m², from the avatar's level set; 0 without one
  /// Wadell's sphericity π^⅓ (6V)^⅔ / A from the avatar (1 for a sphere); 0 without one.
  std::vector<double> sphericity;
  std::vector<std::uint32_t> coordination;  ///< grains in contact (ContactList), 0 if unknown

  [[nodiscard]] std::size_t size() const { return id.size(); }
  /// Resizes every column to `n` rows (new rows zeroed, identity orientation).
  void resize(std::size_t n);
  /// Asserts that every column has the same length. Returns false on mismatch.
  [[nodiscard]] bool consistent() const;

  friend bool operator==(const GrainTable&, const GrainTable&) = default;
};

}  // namespace burrow
