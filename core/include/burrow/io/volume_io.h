#pragma once
// Reading and writing 3D images: multi-page TIFF (classic and BigTIFF), a folder of
// numbered 2D TIFF slices, raw binary with a JSON sidecar, and volumes inside HDF5.
//
// The format follows the path: a directory is a folder of slices; `.tif`/`.tiff` a
// multi-page stack; `.raw` raw voxels described by `PATH.json`; `.h5`/`.hdf5` an HDF5
// dataset (`ReadOptions::hdf5_dataset`). Voxel types: uint8, uint16, float32, uint32.
//
// Readers stream: `open_volume` reads one z slice at a time with memory bounded by a
// slice, so volumes larger than memory can be processed. Voxel size comes from metadata
// (ImageJ or OME descriptions, the sidecar, HDF5 attributes) or from the caller; it is
// never silently assumed. Every error names the file and says what was expected.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "burrow/model/volume.h"
#include "burrow/progress.h"

namespace burrow::io {

/// Plausibility limits of a volume, checked before anything is allocated, so that a damaged
/// header or a mistyped option is refused with its value instead of taking the memory: a
/// voxel between 10 nm and 100 mm (given or in the metadata), at most 65,536 voxels along a
/// slice (the widest CT detectors have about 16,000 pixels) and a million slices.
inline constexpr double smallest_voxel_mm = 1e-5;
inline constexpr double largest_voxel_mm = 100;
inline constexpr std::int64_t largest_slice_side = 65536;
inline constexpr std::int64_t largest_slice_count = 1'000'000;

/// Whether a voxel edge of `mm` millimetres is within the limits above (false for NaN).
[[nodiscard]] constexpr bool plausible_voxel_mm(double mm) {
  return mm >= smallest_voxel_mm && mm <= largest_voxel_mm;
}

enum class VolumeFormat : std::uint8_t { tiff_stack, tiff_slices, raw, hdf5 };

[[nodiscard]] const char* volume_format_name(VolumeFormat format);
/// The format a path implies (directory → slices, extension otherwise). Throws FileError
/// for an unknown extension.
[[nodiscard]] VolumeFormat volume_format_of(const std::filesystem::path& path);

struct VolumeInfo {
  std::filesystem::path path;
  VolumeFormat format{VolumeFormat::tiff_stack};
  Index3 dims{0, 0, 0};
  VoxelType type{VoxelType::uint8};
  std::optional<Vec3> spacing;  ///< m; empty when the file does not say
  Vec3 origin{0, 0, 0};         ///< m
  std::string spacing_source;   ///< "ImageJ", "OME", "sidecar", "HDF5", "user", or empty
  bool big_tiff{false};

  [[nodiscard]] std::size_t slice_bytes() const {
    return static_cast<std::size_t>(dims[0] * dims[1]) * voxel_bytes(type);
  }
};

struct ReadOptions {
  /// Isotropic voxel size in mm; overrides the metadata. Must be > 0 and finite.
  std::optional<double> voxel_size_mm;
  /// Dataset inside an HDF5 file.
  std::string hdf5_dataset = "volume";
};

/// Reads the geometry and type without reading voxels. Throws FileError.
[[nodiscard]] VolumeInfo probe_volume(const std::filesystem::path& path,
                                      const ReadOptions& options = {});

/// Streams a volume slice by slice.
class VolumeReader {
 public:
  virtual ~VolumeReader() = default;
  [[nodiscard]] const VolumeInfo& info() const { return info_; }
  /// Reads slice z (0 ≤ z < dims[2]) into `out`, which holds exactly info().slice_bytes().
  /// Sequential z is fastest. Throws FileError (truncated or damaged data).
  virtual void read_slice(std::int64_t z, std::span<std::byte> out) = 0;
  /// Replaces the voxel size the file declares (or supplies a missing one), in metres.
  void override_spacing(Vec3 spacing, std::string source) {
    info_.spacing = spacing;
    info_.spacing_source = std::move(source);
  }

 protected:
  VolumeInfo info_;
};

[[nodiscard]] std::unique_ptr<VolumeReader> open_volume(const std::filesystem::path& path,
                                                        const ReadOptions& options = {});

/// Reads a whole volume into memory. Throws FileError when the voxel size is neither in
/// the metadata nor in `options`.
[[nodiscard]] Volume read_volume(const std::filesystem::path& path, const ReadOptions& options = {},
                                 Progress progress = {});

struct WriteOptions {
  /// Forces BigTIFF; otherwise BigTIFF is used when the stack exceeds 4 GB.
  bool big_tiff = false;
  std::string hdf5_dataset = "volume";
};

/// Writes a volume slice by slice, atomically: nothing appears at the path until
/// finish() returns; a writer destroyed before that removes its temporary output.
class VolumeWriter {
 public:
  virtual ~VolumeWriter() = default;
  /// Writes the next slice (z = 0, 1, 2, … in order); `slice` holds slice_bytes().
  virtual void write_slice(std::span<const std::byte> slice) = 0;
  /// Flushes and moves the result into place. Throws FileError.
  virtual void finish() = 0;
};

/// `geometry` gives dims, type and spacing (required: it is written as metadata).
[[nodiscard]] std::unique_ptr<VolumeWriter> create_volume(const std::filesystem::path& path,
                                                          const VolumeInfo& geometry,
                                                          const WriteOptions& options = {});

/// Writes an in-memory volume. Throws FileError.
void write_volume(const Volume& volume, const std::filesystem::path& path,
                  const WriteOptions& options = {}, Progress progress = {});

}  // namespace burrow::io
