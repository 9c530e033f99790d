#pragma once
// Finding a scan's voxels again: a project keeps large scans as references to their files
// (DESIGN.md), and a project folder may have been moved or opened from elsewhere.

#include <filesystem>

#include "burrow/model/scan.h"
#include "burrow/progress.h"

namespace burrow::io {

/// The file `volume`'s voxels come from: its `source_path` as stored (absolute, or
/// relative to the working directory), else relative to the folder of `project_file`,
/// else a file of that name in that folder or one level below it. Throws FileError naming
/// the places tried when none exists, or when the volume has no source file.
[[nodiscard]] std::filesystem::path locate_scan_file(const Volume& volume,
                                                     const std::filesystem::path& project_file);

/// `scan`'s volume with its voxels: a copy when they are in memory, else read from
/// locate_scan_file with the stored voxel size. Throws FileError when the file's
/// dimensions differ from those stored (it is not the scan the project was made from).
[[nodiscard]] Volume load_scan_voxels(const Scan& scan, const std::filesystem::path& project_file,
                                      Progress progress = {});

}  // namespace burrow::io
