#pragma once
// Removal data made elsewhere, so that the tunnel analysis runs without scans
// (docs/file-format.md "Removal data"): a plain CSV, or the authors' public format.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "burrow/model/project.h"

namespace burrow::io {

/// The largest scan index a removal may name: a time-lapse of ten thousand scans is more
/// than any experiment (the paper's has 52); beyond it a file is damaged, and a project of
/// as many frames would be made from it.
inline constexpr std::int32_t largest_scan_index = 10000;

/// Initial centroids and removal frames of grains, as read.
struct RemovalData {
  std::vector<std::uint32_t> id;
  std::vector<Vec3> centroid;               ///< m
  std::vector<std::int32_t> removal_frame;  ///< first frame the grain is gone; −1 never
};

/// A CSV with the header `id,x,y,z,removed_scan`: positions in voxels of `voxel_size`
/// (m), removed_scan −1 for never. Throws FileError naming the file and line for a
/// missing header, a wrong number of fields, a non-number, NaN, a duplicate id or a removal
/// frame below −1; ParameterError for a non-positive voxel size.
[[nodiscard]] RemovalData read_removal_csv(const std::filesystem::path& path, double voxel_size);

/// Writes `data` as the CSV read_removal_csv reads (positions in voxels of `voxel_size`, m;
/// −1 for never removed), atomically. Throws FileError naming the file when it cannot be
/// written, ParameterError for a non-positive voxel size.
void write_removal_csv(const RemovalData& data, const std::filesystem::path& path,
                       double voxel_size);

/// The authors' format (CaltechDATA D1.1996): `positions` has one `x y z` per line (voxels),
/// `flags` one row per grain of 0/1 per scan (whitespace or commas); grain i (from 1) is line
/// i of both. The removal frame is the first column with a 1; flags must stay 1 once set.
/// Columns after `max_frames` (when > 0) are ignored (the authors' last column resets).
[[nodiscard]] RemovalData read_removal_flags(const std::filesystem::path& positions,
                                             const std::filesystem::path& flags, double voxel_size,
                                             std::size_t max_frames = 0);

/// A project of the removal data: one grain row per entry (id, centroid; sizes unknown),
/// the excavation's frames 0 .. the last removal frame (times 10 minutes apart, the
/// paper's interval, as the data give none) and removal frames.
[[nodiscard]] Project project_from_removals(const RemovalData& data);

}  // namespace burrow::io
