#include "burrow/io/volume_io.h"

#include <algorithm>
#include <cmath>

#include "burrow/error.h"
#include "burrow/io/file_guard.h"
#include "volume_backends.h"

namespace burrow::io {

namespace fs = std::filesystem;

const char* volume_format_name(VolumeFormat format) {
  switch (format) {
    case VolumeFormat::tiff_stack:
      return "TIFF stack";
    case VolumeFormat::tiff_slices:
      return "TIFF slices";
    case VolumeFormat::raw:
      return "raw";
    case VolumeFormat::hdf5:
      return "HDF5";
  }
  return "?";
}

VolumeFormat volume_format_of(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec))
    return VolumeFormat::tiff_slices;
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".tif" || ext == ".tiff")
    return VolumeFormat::tiff_stack;
  if (ext == ".raw")
    return VolumeFormat::raw;
  if (ext == ".h5" || ext == ".hdf5")
    return VolumeFormat::hdf5;
  if (ext.empty())
    return VolumeFormat::tiff_slices;  // a folder still to be created
  throw FileError("'" + path.string() + "': unknown volume format '" + ext +
                  "'; expected .tif/.tiff, a folder of slices, .raw (with .raw.json) or .h5");
}

namespace detail {

std::uint64_t checked_volume_bytes(const fs::path& path, Index3 dims, VoxelType type) {
  if (dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0) {
    throw FileError("'" + path.string() + "': dimensions " + std::to_string(dims[0]) + "×" +
                    std::to_string(dims[1]) + "×" + std::to_string(dims[2]) +
                    "; expected positive sizes");
  }
  // Before anything is allocated: a damaged or hostile header must not take the memory.
  // The largest CT detectors are about 16,000 pixels wide.
  if (dims[0] > largest_slice_side || dims[1] > largest_slice_side ||
      dims[2] > largest_slice_count) {
    throw FileError("'" + path.string() + "': dimensions " + std::to_string(dims[0]) + "×" +
                    std::to_string(dims[1]) + "×" + std::to_string(dims[2]) +
                    "; expected at most " + std::to_string(largest_slice_side) + "×" +
                    std::to_string(largest_slice_side) + " voxels a slice and " +
                    std::to_string(largest_slice_count) + " slices (a damaged header?)");
  }
  std::uint64_t bytes = voxel_bytes(type);
  for (const auto d : dims) {
    if (__builtin_mul_overflow(bytes, static_cast<std::uint64_t>(d), &bytes) ||
        bytes > (std::uint64_t{1} << 50)) {
      throw FileError("'" + path.string() + "': dimensions " + std::to_string(dims[0]) + "×" +
                      std::to_string(dims[1]) + "×" + std::to_string(dims[2]) +
                      " overflow (more than 1 PiB)");
    }
  }
  return bytes;
}

}  // namespace detail

namespace {

std::string millimetres(double mm) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", mm);
  return text;
}

void apply_options(VolumeReader& reader, const ReadOptions& options) {
  if (options.voxel_size_mm) {
    const double mm = *options.voxel_size_mm;
    if (!plausible_voxel_mm(mm)) {
      throw FileError("'" + reader.info().path.string() + "': voxel size " + millimetres(mm) +
                      " mm given; expected between " + millimetres(smallest_voxel_mm) + " and " +
                      millimetres(largest_voxel_mm) + " mm");
    }
    reader.override_spacing(Vec3{mm * 1e-3, mm * 1e-3, mm * 1e-3}, "user");
  }
  if (const auto& spacing = reader.info().spacing) {
    for (const double m : *spacing)
      if (!plausible_voxel_mm(m * 1e3))
        throw FileError("'" + reader.info().path.string() + "': voxel size " +
                        millimetres(m * 1e3) + " mm in its metadata (" +
                        reader.info().spacing_source + "); expected between " +
                        millimetres(smallest_voxel_mm) + " and " + millimetres(largest_voxel_mm) +
                        " mm: give the right one (--voxel-size MM)");
  }
}

}  // namespace

std::unique_ptr<VolumeReader> open_volume(const fs::path& path, const ReadOptions& options) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status))
    throw FileError("'" + path.string() + "': no such file or folder");
  // Asked before anything opens it: open() of a pipe blocks until a writer comes.
  if (!fs::is_regular_file(status) && !fs::is_directory(status))
    throw FileError("'" + path.string() +
                    "' is not a regular file (a device, a pipe or a socket); expected a volume "
                    "file or a folder of slices");
  std::unique_ptr<VolumeReader> reader;
  switch (volume_format_of(path)) {
    case VolumeFormat::tiff_stack:
      reader = detail::open_tiff_stack(path);
      break;
    case VolumeFormat::tiff_slices:
      reader = detail::open_tiff_slices(path);
      break;
    case VolumeFormat::raw:
      reader = detail::open_raw(path);
      break;
    case VolumeFormat::hdf5:
      reader = detail::open_hdf5_volume(path, options.hdf5_dataset);
      break;
  }
  apply_options(*reader, options);
  return reader;
}

VolumeInfo probe_volume(const fs::path& path, const ReadOptions& options) {
  return open_volume(path, options)->info();
}

Volume read_volume(const fs::path& path, const ReadOptions& options, Progress progress) {
  auto reader = open_volume(path, options);
  const VolumeInfo& info = reader->info();
  if (!info.spacing) {
    throw FileError("'" + path.string() +
                    "': the voxel size is not in the file's metadata; give it (--voxel-size MM)");
  }
  Volume v = Volume::allocate(info.dims, *info.spacing, info.type);
  v.origin = info.origin;
  v.source_path = path.string();
  const std::size_t slice = info.slice_bytes();
  progress.begin_step("reading " + path.filename().string());
  for (std::int64_t z = 0; z < info.dims[2]; ++z) {
    progress.check_cancelled();
    reader->read_slice(
        z, std::span<std::byte>(v.voxels).subspan(static_cast<std::size_t>(z) * slice, slice));
    progress.update(double(z + 1) / double(info.dims[2]));
  }
  return v;
}

std::unique_ptr<VolumeWriter> create_volume(const fs::path& path, const VolumeInfo& geometry,
                                            const WriteOptions& options) {
  detail::checked_volume_bytes(path, geometry.dims, geometry.type);
  remove_stale_temporaries(path);  // of writes killed before they committed
  if (!geometry.spacing) {
    throw FileError("'" + path.string() + "': cannot write a volume without a voxel size");
  }
  switch (volume_format_of(path)) {
    case VolumeFormat::tiff_stack: {
      const bool big =
          options.big_tiff || detail::checked_volume_bytes(path, geometry.dims, geometry.type) >
                                  (std::uint64_t{4000} << 20);
      return detail::create_tiff_stack(path, geometry, big);
    }
    case VolumeFormat::tiff_slices:
      return detail::create_tiff_slices(path, geometry);
    case VolumeFormat::raw:
      return detail::create_raw(path, geometry);
    case VolumeFormat::hdf5:
      return detail::create_hdf5_volume(path, geometry, options.hdf5_dataset);
  }
  return nullptr;
}

void write_volume(const Volume& volume, const fs::path& path, const WriteOptions& options,
                  Progress progress) {
  if (!volume.in_memory()) {
    throw FileError("'" + path.string() + "': the volume has no voxels in memory to write");
  }
  VolumeInfo geometry;
  geometry.dims = volume.dims;
  geometry.type = volume.type;
  geometry.spacing = volume.spacing;
  geometry.origin = volume.origin;
  auto writer = create_volume(path, geometry, options);
  const std::size_t slice = geometry.slice_bytes();
  progress.begin_step("writing " + path.filename().string());
  for (std::int64_t z = 0; z < volume.dims[2]; ++z) {
    progress.check_cancelled();
    writer->write_slice(std::span<const std::byte>(volume.voxels)
                            .subspan(static_cast<std::size_t>(z) * slice, slice));
    progress.update(double(z + 1) / double(volume.dims[2]));
  }
  writer->finish();
}

}  // namespace burrow::io
