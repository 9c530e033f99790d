#pragma once
// A command's outputs never overwrite its inputs: `segment --scan a.tif --out a.tif` would
// turn the scan into a project, `export --grains-csv p.burrow` the project into a table.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "burrow/model/project.h"

namespace burrow::cli {

/// A file named on the command line, and the option that named it (for the message).
struct NamedPath {
  std::string option;
  std::filesystem::path path;
};

/// Refuses (ParameterError naming both options and the file) a command with an output that
/// is the same file as one of its inputs (hard and symbolic links included), or as another
/// of its outputs. Empty paths (options not given) are skipped. A command that updates a
/// project in place lists the project as an input only where it must not be replaced.
void refuse_overwriting(std::string_view command, const std::vector<NamedPath>& inputs,
                        const std::vector<NamedPath>& outputs);

/// The files a project reads from beside itself (the scans it was made from), as inputs of
/// a command on it: writing an export over one would destroy the data the project cites.
[[nodiscard]] std::vector<NamedPath> scans_of(const Project& project);

}  // namespace burrow::cli
