#include "burrow/model/volume.h"

#include <cassert>
#include <cstring>

#include "burrow/error.h"

namespace burrow {

std::size_t voxel_bytes(VoxelType type) {
  switch (type) {
    case VoxelType::uint8:
      return 1;
    case VoxelType::uint16:
      return 2;
    case VoxelType::float32:
    case VoxelType::uint32:
      return 4;
  }
  assert(false && "unknown VoxelType");
  return 0;
}

const char* voxel_type_name(VoxelType type) {
  switch (type) {
    case VoxelType::uint8:
      return "uint8";
    case VoxelType::uint16:
      return "uint16";
    case VoxelType::float32:
      return "float32";
    case VoxelType::uint32:
      return "uint32";
  }
  assert(false && "unknown VoxelType");
  return "?";
}

VoxelType voxel_type_from_name(const std::string& name) {
  for (VoxelType t : {VoxelType::uint8, VoxelType::uint16, VoxelType::float32, VoxelType::uint32}) {
    if (name == voxel_type_name(t)) {
      return t;
    }
  }
  throw ParameterError("unknown voxel type '" + name +
                       "' (expected uint8, uint16, float32 or uint32)");
}

// Only the assertions below use these; release builds compile them out.
namespace {
template <typename T>
constexpr VoxelType voxel_type_of();
template <>
[[maybe_unused]] constexpr VoxelType voxel_type_of<std::uint8_t>() {
  return VoxelType::uint8;
}
template <>
[[maybe_unused]] constexpr VoxelType voxel_type_of<std::uint16_t>() {
  return VoxelType::uint16;
}
template <>
[[maybe_unused]] constexpr VoxelType voxel_type_of<float>() {
  return VoxelType::float32;
}
template <>
[[maybe_unused]] constexpr VoxelType voxel_type_of<std::uint32_t>() {
  return VoxelType::uint32;
}
}  // namespace

template <typename T>
std::span<const T> Volume::as() const {
  assert(voxel_type_of<T>() == type);
  return {reinterpret_cast<const T*>(voxels.data()), voxels.size() / sizeof(T)};
}

template <typename T>
std::span<T> Volume::as() {
  assert(voxel_type_of<T>() == type);
  return {reinterpret_cast<T*>(voxels.data()), voxels.size() / sizeof(T)};
}

template std::span<const std::uint8_t> Volume::as<std::uint8_t>() const;
template std::span<const std::uint16_t> Volume::as<std::uint16_t>() const;
template std::span<const float> Volume::as<float>() const;
template std::span<const std::uint32_t> Volume::as<std::uint32_t>() const;
template std::span<std::uint8_t> Volume::as<std::uint8_t>();
template std::span<std::uint16_t> Volume::as<std::uint16_t>();
template std::span<float> Volume::as<float>();
template std::span<std::uint32_t> Volume::as<std::uint32_t>();

double Volume::value(std::size_t i) const {
  switch (type) {
    case VoxelType::uint8:
      return as<std::uint8_t>()[i];
    case VoxelType::uint16:
      return as<std::uint16_t>()[i];
    case VoxelType::float32:
      return as<float>()[i];
    case VoxelType::uint32:
      return as<std::uint32_t>()[i];
  }
  return 0;
}

Volume Volume::allocate(Index3 dims, Vec3 spacing, VoxelType type) {
  assert(dims[0] > 0 && dims[1] > 0 && dims[2] > 0);
  Volume v;
  v.dims = dims;
  v.spacing = spacing;
  v.type = type;
  v.voxels.assign(static_cast<std::size_t>(v.voxel_count()) * voxel_bytes(type), std::byte{0});
  return v;
}

}  // namespace burrow
