#include "output_guard.h"

#include "burrow/error.h"
#include "burrow/io/file_guard.h"

namespace burrow::cli {

void refuse_overwriting(std::string_view command, const std::vector<NamedPath>& inputs,
                        const std::vector<NamedPath>& outputs) {
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const NamedPath& out = outputs[k];
    if (out.path.empty())
      continue;
    for (const NamedPath& in : inputs)
      if (!in.path.empty() && io::same_file(in.path, out.path))
        throw ParameterError(std::string(command) + ": " + out.option + " '" + out.path.string() +
                             "' is the same file as " + in.option + " '" + in.path.string() +
                             "'; an output never replaces an input: choose another name");
    for (std::size_t j = 0; j < k; ++j)
      if (!outputs[j].path.empty() && io::same_file(outputs[j].path, out.path))
        throw ParameterError(std::string(command) + ": " + out.option + " and " +
                             outputs[j].option + " both name '" + out.path.string() +
                             "'; expected a file of its own for each");
  }
}

std::vector<NamedPath> scans_of(const Project& project) {
  std::vector<NamedPath> out;
  for (const Scan& scan : project.scans)
    if (!scan.volume.source_path.empty())
      out.push_back({"the scan the project was made from", scan.volume.source_path});
  return out;
}

}  // namespace burrow::cli
