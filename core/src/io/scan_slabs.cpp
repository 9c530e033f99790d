#include "burrow/io/scan_slabs.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>
#include <utility>

#include "burrow/error.h"

namespace burrow::io {

namespace {

std::string dims_text(const Index3& d) {
  return std::to_string(d[0]) + " x " + std::to_string(d[1]) + " x " + std::to_string(d[2]);
}

// The reader of a streamed scan's file, refused when the file no longer matches the scan
// (it was replaced since the scan was opened).
std::unique_ptr<VolumeReader> open_matching(const Volume& scan, const ReadOptions& options) {
  if (scan.source_path.empty())
    throw FileError("a scan with no voxels in memory and no file to read them from");
  ReadOptions unscaled = options;
  unscaled.voxel_size_mm.reset();  // the scan's spacing rules; the file need not declare one
  std::unique_ptr<VolumeReader> reader = open_volume(scan.source_path, unscaled);
  const VolumeInfo& info = reader->info();
  if (info.dims != scan.dims || info.type != scan.type) {
    throw FileError("'" + scan.source_path + "': " + dims_text(info.dims) + " voxels of " +
                    voxel_type_name(info.type) + "; expected " + dims_text(scan.dims) + " of " +
                    voxel_type_name(scan.type) + " as when it was opened (was the file replaced?)");
  }
  return reader;
}

}  // namespace

ScanSlabs::ScanSlabs(const Volume& scan, ReadOptions options)
    : scan_(scan), options_(std::move(options)) {}

ScanSlabs::~ScanSlabs() = default;

SlabView ScanSlabs::slices(std::int64_t z_begin, std::int64_t z_end) {
  assert(0 <= z_begin && z_begin < z_end && z_end <= scan_.dims[2]);
  const auto plane = static_cast<std::size_t>(scan_.dims[0] * scan_.dims[1]);
  const std::size_t bytes = voxel_bytes(scan_.type);
  SlabView view;
  view.type = scan_.type;
  view.first = static_cast<std::size_t>(z_begin) * plane;
  view.count = static_cast<std::size_t>(z_end - z_begin) * plane;
  if (scan_.in_memory()) {
    view.bytes = scan_.voxels.data() + view.first * bytes;
    return view;
  }
  if (!reader_)
    reader_ = open_matching(scan_, options_);
  // Grown, never shrunk: a pass reads slabs of one size, and the watershed's blocks re-read
  // theirs.
  if (buffer_.size() < view.count * bytes)
    buffer_.resize(view.count * bytes);
  const std::size_t slice_bytes = plane * bytes;
  for (std::int64_t z = z_begin; z < z_end; ++z) {
    reader_->read_slice(z, std::span<std::byte>(buffer_).subspan(
                               static_cast<std::size_t>(z - z_begin) * slice_bytes, slice_bytes));
  }
  view.bytes = buffer_.data();
  return view;
}

std::int64_t pass_slab_slices(const Volume& scan) {
  const double slice_bytes = double(scan.dims[0] * scan.dims[1]) * double(voxel_bytes(scan.type));
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(64e6 / std::max(1.0, slice_bytes)));
}

ValueRange value_range(const Volume& scan) {
  ValueRange range;
  range.lo = std::numeric_limits<double>::infinity();
  range.hi = -range.lo;
  range.first_non_finite = static_cast<std::size_t>(scan.voxel_count());
  ScanSlabs slabs(scan);
  const std::int64_t slab_slices = pass_slab_slices(scan);
  for (std::int64_t z = 0; z < scan.dims[2]; z += slab_slices) {
    const SlabView slab = slabs.slices(z, std::min(scan.dims[2], z + slab_slices));
    for (std::size_t i = slab.first; i < slab.first + slab.count; ++i) {
      const double v = slab.value(i);
      if (!std::isfinite(v)) {
        range.first_non_finite = i;
        return range;
      }
      range.lo = std::min(range.lo, v);
      range.hi = std::max(range.hi, v);
    }
  }
  return range;
}

Volume open_scan(const std::filesystem::path& path, const ReadOptions& options) {
  const VolumeInfo info = probe_volume(path, options);
  if (!info.spacing) {
    throw FileError("'" + path.string() +
                    "': the voxel size is not in the file's metadata; give it (--voxel-size MM)");
  }
  Volume scan;
  scan.dims = info.dims;
  scan.spacing = *info.spacing;
  scan.origin = info.origin;
  scan.type = info.type;
  scan.source_path = path.string();
  return scan;
}

Volume load_voxels(const Volume& scan, Progress progress) {
  if (scan.in_memory())
    return scan;
  (void)open_matching(scan, {});  // a replaced file is refused before it is read
  ReadOptions options;
  options.voxel_size_mm = scan.spacing[0] * 1e3;  // the scan's, whatever the file says
  Volume loaded = read_volume(scan.source_path, options, progress);
  loaded.spacing = scan.spacing;
  loaded.origin = scan.origin;
  loaded.source_checksum = scan.source_checksum;
  return loaded;
}

}  // namespace burrow::io
