#pragma once
// A scan passed over in slabs of z slices, from memory or streamed from its file.
//
// Segmentation's passes over the grey values (histogram, container, watershed masks,
// porosity) each need only a few slices at a time. A scan whose voxels are not in memory
// (Volume::in_memory() false, `source_path` naming its file) is read slab by slab, so that
// the paper's 1.9·10⁹-voxel scans (3.8 GB of uint16) need not be held while the labels and
// the watershed's buffers are (docs/performance.md "At the paper's scale").

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>

#include "burrow/io/volume_io.h"
#include "burrow/model/large_array.h"
#include "burrow/model/volume.h"

namespace burrow::io {

/// Read-only voxels [first, first + count) of a volume (x fastest), typed at run time.
/// Indices are the volume's linear indices, not the slab's.
struct SlabView {
  VoxelType type{VoxelType::uint8};
  const std::byte* bytes = nullptr;  ///< voxel `first`
  std::size_t first = 0;
  std::size_t count = 0;

  /// The voxel at linear index `index` of the volume as a double.
  [[nodiscard]] double value(std::size_t index) const {
    assert(index >= first && index < first + count);
    const std::size_t local = index - first;
    switch (type) {
      case VoxelType::uint8:
        return double(std::to_integer<std::uint8_t>(bytes[local]));
      case VoxelType::uint16: {
        std::uint16_t v;
        std::memcpy(&v, bytes + 2 * local, 2);
        return v;
      }
      case VoxelType::float32: {
        float v;
        std::memcpy(&v, bytes + 4 * local, 4);
        return v;
      }
      case VoxelType::uint32: {
        std::uint32_t v;
        std::memcpy(&v, bytes + 4 * local, 4);
        return v;
      }
    }
    return 0;
  }
};

/// Hands out slabs of one scan. In memory: views of its voxels, no copy. Otherwise the
/// file at `scan.source_path` is opened on the first read (its geometry and voxel type must
/// be those of `scan`, or FileError) and each slab is read into one reused buffer, which
/// the next read overwrites. One ScanSlabs per thread: it is not shared.
class ScanSlabs {
 public:
  /// `scan` must outlive this object. `options` open the file (the HDF5 dataset); the
  /// voxel size is the scan's, whatever the file says.
  explicit ScanSlabs(const Volume& scan, ReadOptions options = {});
  ~ScanSlabs();
  ScanSlabs(const ScanSlabs&) = delete;
  ScanSlabs& operator=(const ScanSlabs&) = delete;

  /// Slices [z_begin, z_end) (0 ≤ z_begin < z_end ≤ dims[2]). Throws FileError when the
  /// file cannot be read.
  [[nodiscard]] SlabView slices(std::int64_t z_begin, std::int64_t z_end);
  /// Whether slabs come from the file rather than from memory.
  [[nodiscard]] bool streamed() const { return !scan_.in_memory(); }

 private:
  const Volume& scan_;
  ReadOptions options_;
  std::unique_ptr<VolumeReader> reader_;
  LargeVector<std::byte> buffer_;
};

/// How many slices a streamed pass reads at once: about 64 MB of voxels, at least one slice.
[[nodiscard]] std::int64_t pass_slab_slices(const Volume& scan);

/// Calls `visit(view, z_begin, z_end)` for consecutive slabs of at most `slab_slices`
/// slices covering the scan, in increasing z.
template <typename Visit>
void for_each_slab(const Volume& scan, std::int64_t slab_slices, Visit&& visit) {
  assert(slab_slices > 0);
  ScanSlabs slabs(scan);
  for (std::int64_t z = 0; z < scan.dims[2]; z += slab_slices) {
    const std::int64_t end = std::min(scan.dims[2], z + slab_slices);
    visit(slabs.slices(z, end), z, end);
  }
}

/// The smallest and largest voxel values of a scan, in one pass over its slabs, and where
/// the first value that is not finite lies.
struct ValueRange {
  double lo = 0, hi = 0;  ///< over the voxels before the first non-finite one
  /// Linear index of the first NaN or infinite voxel; voxel_count() when there is none.
  std::size_t first_non_finite = 0;
};
[[nodiscard]] ValueRange value_range(const Volume& scan);

/// The scan at `path` without its voxels: geometry, type and `source_path`, ready to be
/// passed over with ScanSlabs (segment::run_grain_stage reads it so). Throws FileError, as
/// read_volume does, when the voxel size is neither in the metadata nor in `options`.
[[nodiscard]] Volume open_scan(const std::filesystem::path& path, const ReadOptions& options = {});

/// `scan` with its voxels in memory: a copy when they already are, read from its file
/// otherwise (checked as ScanSlabs checks it).
[[nodiscard]] Volume load_voxels(const Volume& scan, Progress progress = {});

}  // namespace burrow::io
