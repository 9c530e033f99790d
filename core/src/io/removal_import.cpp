#include "burrow/io/removal_import.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <unordered_set>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"

namespace burrow::io {

namespace {

void check_voxel_size(double voxel_size) {
  if (!(voxel_size > 0) || !std::isfinite(voxel_size))
    throw ParameterError("removal data: voxel size " + std::to_string(voxel_size * 1e3) +
                         " mm; expected a positive size (--voxel-size)");
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  for (const char c : line) {
    if (c == ',' || c == ' ' || c == '\t') {
      if (!field.empty())
        out.push_back(field);
      field.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  if (!field.empty())
    out.push_back(field);
  return out;
}

double number(const std::string& text, const std::filesystem::path& path, std::size_t line) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
    throw FileError("'" + path.string() + "' line " + std::to_string(line) + ": '" + text +
                    "' is not a finite number");
  return v;
}

std::ifstream open(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in)
    throw FileError("'" + path.string() + "': cannot be read");
  return in;
}

}  // namespace

void write_removal_csv(const RemovalData& data, const std::filesystem::path& path,
                       double voxel_size) {
  check_voxel_size(voxel_size);
  std::string text = "id,x,y,z,removed_scan\n";
  char line[160];
  for (std::size_t i = 0; i < data.id.size(); ++i) {
    const Vec3& c = data.centroid[i];
    // %.9g: a micrometre in a metre-sized sample survives the voxel division.
    std::snprintf(line, sizeof line, "%u,%.9g,%.9g,%.9g,%d\n", data.id[i], c[0] / voxel_size,
                  c[1] / voxel_size, c[2] / voxel_size, data.removal_frame[i]);
    text += line;
  }
  write_file_atomically(path, text);
}

RemovalData read_removal_csv(const std::filesystem::path& path, double voxel_size) {
  check_voxel_size(voxel_size);
  std::ifstream in = open(path);
  std::string line;
  std::size_t line_number = 0;
  RemovalData data;
  std::unordered_set<std::uint32_t> seen;
  while (std::getline(in, line)) {
    ++line_number;
    const std::vector<std::string> f = split(line);
    if (f.empty())
      continue;
    if (line_number == 1) {
      if (f != std::vector<std::string>{"id", "x", "y", "z", "removed_scan"})
        throw FileError("'" + path.string() +
                        "' line 1: expected the header id,x,y,z,removed_scan");
      continue;
    }
    if (f.size() != 5)
      throw FileError("'" + path.string() + "' line " + std::to_string(line_number) + ": " +
                      std::to_string(f.size()) + " fields, expected 5 (id,x,y,z,removed_scan)");
    const double id = number(f[0], path, line_number);
    const double frame = number(f[4], path, line_number);
    if (id < 1 || id != std::floor(id) || id > 4e9)
      throw FileError("'" + path.string() + "' line " + std::to_string(line_number) + ": id " +
                      f[0] + "; expected a whole number from 1 to 4000000000");
    // Checked here, as a double: cast first, 2147483648 would wrap to a removal.
    if (frame < -1 || frame != std::floor(frame) || frame > largest_scan_index)
      throw FileError("'" + path.string() + "' line " + std::to_string(line_number) +
                      ": removed_scan " + f[4] +
                      "; expected -1 (never removed) or a scan index "
                      "from 0 to " +
                      std::to_string(largest_scan_index));
    if (!seen.insert(static_cast<std::uint32_t>(id)).second)
      throw FileError("'" + path.string() + "' line " + std::to_string(line_number) +
                      ": grain id " + f[0] + " appears twice");
    data.id.push_back(static_cast<std::uint32_t>(id));
    Vec3 centroid{};
    for (int axis = 0; axis < 3; ++axis) {
      const double v = number(f[1 + axis], path, line_number);
      if (!std::isfinite(v) || std::abs(v) > 1e9)
        throw FileError("'" + path.string() + "' line " + std::to_string(line_number) + ": " +
                        "xyz"[axis] + " = " + f[1 + axis] +
                        "; expected a finite coordinate in voxels");
      centroid[axis] = v * voxel_size;
    }
    data.centroid.push_back(centroid);
    data.removal_frame.push_back(static_cast<std::int32_t>(frame));
  }
  if (line_number == 0)
    throw FileError("'" + path.string() + "': empty; expected the header id,x,y,z,removed_scan");
  return data;
}

RemovalData read_removal_flags(const std::filesystem::path& positions,
                               const std::filesystem::path& flags, double voxel_size,
                               std::size_t max_frames) {
  check_voxel_size(voxel_size);
  std::ifstream p = open(positions), q = open(flags);
  RemovalData data;
  std::string a, b;
  std::size_t line = 0, columns = 0;
  while (true) {
    const bool more_p = static_cast<bool>(std::getline(p, a));
    const bool more_q = static_cast<bool>(std::getline(q, b));
    if (!more_p && !more_q)
      break;
    ++line;
    if (more_p != more_q)
      throw FileError("'" + (more_p ? flags : positions).string() + "': ends at line " +
                      std::to_string(line - 1) + ", but '" + (more_p ? positions : flags).string() +
                      "' goes on; expected one line per grain in both");
    const auto xyz = split(a);
    auto row = split(b);
    if (xyz.size() != 3)
      throw FileError("'" + positions.string() + "' line " + std::to_string(line) + ": " +
                      std::to_string(xyz.size()) + " numbers, expected x y z");
    if (max_frames > 0 && row.size() > max_frames)
      row.resize(max_frames);
    if (line == 1)
      columns = row.size();
    if (row.size() != columns || columns == 0)
      throw FileError("'" + flags.string() + "' line " + std::to_string(line) + ": " +
                      std::to_string(row.size()) + " flags, expected " + std::to_string(columns));
    if (columns > static_cast<std::size_t>(largest_scan_index) + 1)
      throw FileError("'" + flags.string() + "' line " + std::to_string(line) + ": " +
                      std::to_string(columns) + " flags, one a scan; expected at most " +
                      std::to_string(largest_scan_index + 1) + " (or give --max-frames)");
    std::int32_t first = Excavation::never_removed;
    for (std::size_t c = 0; c < row.size(); ++c) {
      const double v = number(row[c], flags, line);
      if (v != 0 && v != 1)
        throw FileError("'" + flags.string() + "' line " + std::to_string(line) + ": flag '" +
                        row[c] + "'; expected 0 or 1");
      if (v == 1 && first < 0)
        first = static_cast<std::int32_t>(c);
      if (v == 0 && first >= 0)
        throw FileError("'" + flags.string() + "' line " + std::to_string(line) +
                        ": the grain comes back in column " + std::to_string(c) +
                        " after being removed in column " + std::to_string(first) +
                        "; flags must stay 1 once set");
    }
    data.id.push_back(static_cast<std::uint32_t>(line));
    data.centroid.push_back({number(xyz[0], positions, line) * voxel_size,
                             number(xyz[1], positions, line) * voxel_size,
                             number(xyz[2], positions, line) * voxel_size});
    data.removal_frame.push_back(first);
  }
  return data;
}

Project project_from_removals(const RemovalData& data) {
  Project p;
  GrainTable& g = p.grains;
  g.resize(data.id.size());
  std::int32_t last = 0;
  for (std::size_t r = 0; r < data.id.size(); ++r) {
    g.id[r] = data.id[r];
    g.centroid[r] = data.centroid[r];
    last = std::max(last, data.removal_frame[r]);
  }
  for (std::int32_t f = 0; f <= last; ++f) {
    p.excavation.frame_indices.push_back(f);
    p.excavation.frame_times_minutes.push_back(10.0 * f);
  }
  p.excavation.removal_frame = data.removal_frame;
  p.excavation.moved.assign(data.id.size(), 0);
  return p;
}

}  // namespace burrow::io
