#pragma once
// The `.burrow` project file: one HDF5 file, schema documented in docs/file-format.md.

#include <cstdint>
#include <filesystem>
#include <string>

#include "burrow/model/project.h"
#include "burrow/progress.h"

namespace burrow::io {

/// Schema version this build writes. Files with a larger version are refused.
inline constexpr std::int64_t project_schema_version = 1;
/// Value of the root attribute `format` that marks a Burrow project.
inline constexpr const char* project_format_tag = "burrow-project";

/// Writes `project` to `path` atomically: a temporary file beside `path` is written,
/// flushed and renamed over `path`, so a crash or a full disk never leaves a half-written
/// project. Throws FileError (naming the path) on failure, Cancelled when cancelled; in
/// both cases `path` is untouched.
void save_project(const Project& project, const std::filesystem::path& path,
                  Progress progress = {});

/// Reads a project. Throws FileError naming the path when the file does not exist, is
/// not HDF5, is not a Burrow project, is truncated or damaged (its seal, a checksum of the
/// whole file, is checked before HDF5 reads it), or has a newer schema.
[[nodiscard]] Project load_project(const std::filesystem::path& path, Progress progress = {});

/// Accepts a change another program made to a project (h5py, h5repack): the file must
/// load with every check but its seal (see docs/file-format.md "The seal"), then its seal
/// is written anew in place. Throws FileError naming the path when it does not load or has
/// no room for a seal.
void reseal_project(const std::filesystem::path& path);

/// What `info` prints without loading the bulk arrays.
struct ProjectSummary {
  std::int64_t schema_version{0};
  std::string software_version;  ///< Burrow version that wrote the file
  std::string name;
  std::uint64_t scans{0};
  std::uint64_t grains{0};
  std::uint64_t avatars{0};
  std::uint64_t avatar_nodes{0};
  std::uint64_t removed_grains{0};
  std::uint64_t frames{0};
  std::uint64_t tunnels{0};
  std::uint64_t simulation_frames{0};
  std::vector<std::string> stages;  ///< stages with provenance
  std::uintmax_t file_bytes{0};
};

/// Opens the file and reads only its summary; same errors as load_project.
[[nodiscard]] ProjectSummary summarize_project(const std::filesystem::path& path);

}  // namespace burrow::io
