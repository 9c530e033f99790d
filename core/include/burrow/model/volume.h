#pragma once
// A 3D image: voxel grid geometry, value type and (optionally) the voxels themselves.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "burrow/model/large_array.h"
#include "burrow/model/types.h"

namespace burrow {

enum class VoxelType : std::uint8_t { uint8, uint16, float32, uint32 };

/// Bytes per voxel of `type`.
[[nodiscard]] std::size_t voxel_bytes(VoxelType type);
/// "uint8", "uint16", "float32", "uint32".
[[nodiscard]] const char* voxel_type_name(VoxelType type);
/// Inverse of voxel_type_name; throws ParameterError naming `name` when unknown.
[[nodiscard]] VoxelType voxel_type_from_name(const std::string& name);

/// A regular 3D grid of voxels, x varying fastest, then y, then z (z is up).
///
/// Large scans are not held in memory: `voxels` is then empty and `source_path` and
/// `source_checksum` say where the data is. Voxel (i, j, k) has its centre at
/// origin + (i, j, k) * spacing.
struct Volume {
  Index3 dims{0, 0, 0};   ///< voxel counts along x, y, z
  Vec3 spacing{0, 0, 0};  ///< voxel edge lengths (m); all > 0 for a valid volume
  Vec3 origin{0, 0, 0};   ///< centre of voxel (0, 0, 0) (m)
  VoxelType type{VoxelType::uint8};
  LargeVector<std::byte> voxels;  ///< dims[0]*dims[1]*dims[2]*voxel_bytes(type) bytes, or empty
  std::string source_path;        ///< file the voxels come from; empty for generated data
  std::string source_checksum;    ///< content checksum of source_path (see io/checksum.h)

  [[nodiscard]] std::int64_t voxel_count() const { return dims[0] * dims[1] * dims[2]; }
  [[nodiscard]] bool in_memory() const { return !voxels.empty(); }

  /// Typed view of the in-memory voxels. Asserts that T matches `type`.
  template <typename T>
  [[nodiscard]] std::span<const T> as() const;
  template <typename T>
  [[nodiscard]] std::span<T> as();

  /// The in-memory voxel at linear index `i` (x fastest) as a double, whatever the type.
  [[nodiscard]] double value(std::size_t i) const;

  /// Allocates zeroed voxels for the given geometry.
  static Volume allocate(Index3 dims, Vec3 spacing, VoxelType type);

  friend bool operator==(const Volume&, const Volume&) = default;
};

}  // namespace burrow
