#pragma once
// The format-specific readers and writers behind burrow/io/volume_io.h.

#include <memory>

#include "burrow/io/volume_io.h"

namespace burrow::io::detail {

std::unique_ptr<VolumeReader> open_tiff_stack(const std::filesystem::path& path);
std::unique_ptr<VolumeReader> open_tiff_slices(const std::filesystem::path& folder);
std::unique_ptr<VolumeReader> open_raw(const std::filesystem::path& path);
std::unique_ptr<VolumeReader> open_hdf5_volume(const std::filesystem::path& path,
                                               const std::string& dataset);

std::unique_ptr<VolumeWriter> create_tiff_stack(const std::filesystem::path& path,
                                                const VolumeInfo& geometry, bool big_tiff);
std::unique_ptr<VolumeWriter> create_tiff_slices(const std::filesystem::path& folder,
                                                 const VolumeInfo& geometry);
std::unique_ptr<VolumeWriter> create_raw(const std::filesystem::path& path,
                                         const VolumeInfo& geometry);
std::unique_ptr<VolumeWriter> create_hdf5_volume(const std::filesystem::path& path,
                                                 const VolumeInfo& geometry,
                                                 const std::string& dataset);

/// Product of the dims times the voxel size, or FileError naming `path` on overflow or
/// non-positive dims.
std::uint64_t checked_volume_bytes(const std::filesystem::path& path, Index3 dims, VoxelType type);

}  // namespace burrow::io::detail
