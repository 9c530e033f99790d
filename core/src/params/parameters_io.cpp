#include "burrow/params/parameters_io.h"

#include <toml++/toml.h>
#include <charconv>
#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <type_traits>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"

namespace burrow {

namespace {

/// The shortest text that reads back as the same double (0.05, not 0.050000000000000003).
std::string number_text(double v) {
  char text[64];
  const auto [end, error] = std::to_chars(text, text + sizeof text, v);
  return error == std::errc() ? std::string(text, end) : std::to_string(v);
}

template <typename T>
std::string value_text(const T& v) {
  if constexpr (std::is_same_v<T, bool>)
    return v ? "true" : "false";
  else if constexpr (std::is_same_v<T, double>)
    return number_text(v);
  else
    return std::to_string(static_cast<std::int64_t>(v));
}

std::string unit_suffix(const ParameterSpec& spec, std::string_view before) {
  if (spec.unit.empty() || spec.unit == "1") {
    return "";
  }
  return std::string(before) + std::string(spec.unit);
}

void check_value(const ParameterSpec& spec, double value, std::string_view where) {
  const std::string prefix = std::string(where) + ": parameter '" + std::string(spec.key) + "'";
  if (!std::isfinite(value)) {
    throw ParameterError(prefix + " is " + number_text(value) + ", expected a finite number" +
                         unit_suffix(spec, " in "));
  }
  if (value < spec.min || value > spec.max) {
    throw ParameterError(prefix + " is " + number_text(value) + ", expected a value in [" +
                         number_text(spec.min) + ", " + number_text(spec.max) + "]" +
                         unit_suffix(spec, " "));
  }
}

void collect_keys(const toml::table& table, const std::string& prefix, std::set<std::string>& out) {
  for (const auto& [key, node] : table) {
    const std::string full =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const auto* sub = node.as_table()) {
      collect_keys(*sub, full, out);
    } else {
      out.insert(full);
    }
  }
}

void validate_at(const Parameters& parameters, std::string_view where) {
  visit_parameters(parameters, [&](const ParameterSpec& spec, const auto& field) {
    using T = std::decay_t<decltype(field)>;
    if constexpr (!std::is_same_v<T, bool>) {
      check_value(spec, static_cast<double>(field), where);
    }
  });
}

}  // namespace

void validate(const Parameters& parameters) {
  validate_at(parameters, "parameters");
}

Parameters parameters_from_toml(std::string_view toml_text, std::string_view source_name) {
  const std::string where(source_name);
  toml::table table;
  try {
    table = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& e) {
    const auto& begin = e.source().begin;
    throw ParameterError(where + ":" + std::to_string(begin.line) + ":" +
                         std::to_string(begin.column) + ": " + std::string(e.description()));
  }

  std::set<std::string> given;
  collect_keys(table, "", given);

  Parameters parameters;
  visit_parameters(parameters, [&](const ParameterSpec& spec, auto& field) {
    const std::string key(spec.key);
    given.erase(key);
    const toml::node_view<toml::node> node = table.at_path(spec.key);
    if (!node) {
      return;
    }
    using T = std::decay_t<decltype(field)>;
    const std::string prefix = where + ": parameter '" + key + "'";
    if constexpr (std::is_same_v<T, bool>) {
      const auto v = node.value_exact<bool>();
      if (!v) {
        throw ParameterError(prefix + " must be true or false");
      }
      field = *v;
    } else if constexpr (std::is_same_v<T, double>) {
      if (const auto v = node.value_exact<double>()) {
        field = *v;
      } else if (const auto i = node.value_exact<std::int64_t>()) {
        field = static_cast<double>(*i);
      } else {
        throw ParameterError(prefix + " must be a number" + unit_suffix(spec, " in "));
      }
      check_value(spec, field, where);
    } else {
      const auto i = node.value_exact<std::int64_t>();
      if (!i) {
        throw ParameterError(prefix + " must be an integer");
      }
      check_value(spec, static_cast<double>(*i), where);
      field = static_cast<T>(*i);
    }
  });

  if (!given.empty()) {
    std::string unknown;
    for (const auto& k : given) {
      unknown += (unknown.empty() ? "'" : ", '") + k + "'";
    }
    throw ParameterError(where + ": unknown parameter " + unknown +
                         " (burrow-cli params lists every parameter with its default)");
  }
  validate_at(parameters, where);
  return parameters;
}

Parameters load_parameters(const std::filesystem::path& path) {
  // A parameter file is a few kilobytes; a megabyte is something else given by mistake.
  constexpr std::uintmax_t largest_bytes = 1 << 20;
  return parameters_from_toml(io::read_text_file(path, largest_bytes), path.string());
}

std::string parameters_to_toml(const Parameters& parameters) {
  std::ostringstream out;
  out << "# Burrow parameters. Units are SI unless the key names another unit.\n";
  std::string current_table;
  const Parameters defaults;
  std::vector<std::string> default_texts;
  visit_parameters(defaults, [&](const ParameterSpec&, const auto& field) {
    default_texts.push_back(value_text(field));
  });
  std::size_t index = 0;
  visit_parameters(parameters, [&](const ParameterSpec& spec, const auto& field) {
    const std::string key(spec.key);
    const auto dot = key.find('.');
    const std::string table_name = dot == std::string::npos ? "" : key.substr(0, dot);
    const std::string leaf = dot == std::string::npos ? key : key.substr(dot + 1);
    if (table_name != current_table) {
      out << "\n[" << table_name << "]\n";
      current_table = table_name;
    }
    out << "# " << spec.description;
    if (!spec.unit.empty() && spec.unit != "1") {
      out << " (" << spec.unit << ")";
    }
    out << "; default " << default_texts[index++] << "\n";
    using T = std::decay_t<decltype(field)>;
    out << leaf << " = ";
    if constexpr (std::is_same_v<T, bool>) {
      out << (field ? "true" : "false");
    } else if constexpr (std::is_same_v<T, double>) {
      std::string text = number_text(field);
      // TOML needs a decimal point or exponent to read the value back as a float.
      if (text.find_first_of(".eEn") == std::string::npos) {
        text += ".0";
      }
      out << text;
    } else {
      out << static_cast<std::int64_t>(field);
    }
    out << "\n";
  });
  return out.str();
}

void save_parameters(const Parameters& parameters, const std::filesystem::path& path) {
  io::write_file_atomically(path, parameters_to_toml(parameters));
}

}  // namespace burrow
