#pragma once
// Parameters to and from TOML, and validation.

#include <filesystem>
#include <string>
#include <string_view>

#include "burrow/params/parameters.h"

namespace burrow {

/// Throws ParameterError naming the key when a value is NaN, infinite or outside its
/// bounds (ParameterSpec::min/max).
void validate(const Parameters& parameters);

/// Parses TOML text. Keys not given keep their defaults. Throws ParameterError naming
/// `source_name` and the key for syntax errors, unknown keys, wrong types and invalid
/// values (validate is applied).
[[nodiscard]] Parameters parameters_from_toml(std::string_view toml_text,
                                              std::string_view source_name = "<string>");
/// Reads a TOML file; throws FileError when it cannot be read.
[[nodiscard]] Parameters load_parameters(const std::filesystem::path& path);

/// Every parameter as TOML, grouped by stage, each with its unit and description.
[[nodiscard]] std::string parameters_to_toml(const Parameters& parameters);
/// Writes parameters_to_toml atomically (temporary file + rename).
void save_parameters(const Parameters& parameters, const std::filesystem::path& path);

}  // namespace burrow
