#include "burrow/io/scan_files.h"

#include <string>
#include <system_error>
#include <vector>

#include "burrow/error.h"
#include "burrow/io/volume_io.h"

namespace burrow::io {

namespace fs = std::filesystem;

fs::path locate_scan_file(const Volume& volume, const fs::path& project_file) {
  if (volume.source_path.empty()) {
    throw FileError("the scan has no source file and its voxels are not in the project");
  }
  const fs::path stored(volume.source_path);
  const fs::path folder = project_file.parent_path();
  std::vector<fs::path> tried{stored};
  if (stored.is_relative()) {
    tried.push_back(folder / stored);
  }
  tried.push_back(folder / stored.filename());
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder.empty() ? fs::path(".") : folder, ec)) {
    if (entry.is_directory(ec)) {
      tried.push_back(entry.path() / stored.filename());
    }
  }
  for (const fs::path& p : tried) {
    if (fs::is_regular_file(p, ec)) {
      return p;
    }
  }
  std::string places;
  for (std::size_t k = 0; k < tried.size() && k < 4; ++k) {
    places += (k == 0 ? "'" : ", '") + tried[k].string() + "'";
  }
  throw FileError("scan file '" + volume.source_path + "' not found (looked at " + places +
                  (tried.size() > 4 ? " and the project folder's subfolders" : "") +
                  "); move it back or open the project from its folder");
}

Volume load_scan_voxels(const Scan& scan, const fs::path& project_file, Progress progress) {
  if (scan.volume.in_memory()) {
    return scan.volume;
  }
  const fs::path file = locate_scan_file(scan.volume, project_file);
  ReadOptions options;
  if (scan.volume.spacing[0] > 0) {
    options.voxel_size_mm = scan.volume.spacing[0] * 1e3;
  }
  Volume v = read_volume(file, options, progress);
  if (v.dims != scan.volume.dims) {
    throw FileError("'" + file.string() + "' has " + std::to_string(v.dims[0]) + "×" +
                    std::to_string(v.dims[1]) + "×" + std::to_string(v.dims[2]) +
                    " voxels; the project's scan '" + scan.name + "' has " +
                    std::to_string(scan.volume.dims[0]) + "×" +
                    std::to_string(scan.volume.dims[1]) + "×" +
                    std::to_string(scan.volume.dims[2]));
  }
  v.origin = scan.volume.origin;
  v.spacing = scan.volume.spacing;
  return v;
}

}  // namespace burrow::io
