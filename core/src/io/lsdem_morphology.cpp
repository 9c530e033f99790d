#include "burrow/io/lsdem_morphology.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "burrow/avatar/level_set.h"
#include "burrow/error.h"
#include "burrow/io/atomic_file.h"

namespace burrow::io {

namespace {

void append_number(std::string& out, double value) {
  char buffer[32];
  const int n = std::snprintf(buffer, sizeof buffer, "%.9g", value);
  out.append(buffer, static_cast<std::size_t>(n));
}

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw FileError("'" + path.string() + "': cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Splits a text file into lines (trailing '\r' removed).
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos)
      end = text.size();
    std::string line = text.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r')
      line.pop_back();
    lines.push_back(std::move(line));
    begin = end + 1;
  }
  return lines;
}

// The numbers of one line; every one must parse and be finite.
std::vector<double> numbers(const std::string& line, const std::filesystem::path& path,
                            std::size_t line_number) {
  std::vector<double> out;
  const char* p = line.data();
  const char* end = p + line.size();
  while (p < end) {
    while (p < end && (*p == ' ' || *p == '\t' || *p == ','))
      ++p;
    if (p >= end)
      break;
    double value = 0;
    const auto [next, ec] = std::from_chars(p, end, value);
    if (ec != std::errc() || !std::isfinite(value)) {
      const char* stop = p;
      while (stop < end && *stop != ' ' && *stop != '\t')
        ++stop;
      throw FileError("'" + path.string() + "' line " + std::to_string(line_number) + ": '" +
                      std::string(p, stop) + "' is not a finite number");
    }
    out.push_back(value);
    p = next;
  }
  return out;
}

std::vector<double> expect_count(const std::vector<std::string>& lines, std::size_t index,
                                 std::size_t count, const std::filesystem::path& path,
                                 const char* what) {
  if (index >= lines.size())
    throw FileError("'" + path.string() + "': ends before line " + std::to_string(index + 1) +
                    " (" + what + ")");
  std::vector<double> v = numbers(lines[index], path, index + 1);
  if (v.size() != count)
    throw FileError("'" + path.string() + "' line " + std::to_string(index + 1) + " (" + what +
                    "): " + std::to_string(v.size()) + " numbers, expected " +
                    std::to_string(count));
  return v;
}

std::vector<std::vector<double>> optional_table(const std::filesystem::path& path, std::size_t rows,
                                                std::size_t columns) {
  if (!std::filesystem::exists(path))
    return {};
  const std::vector<std::string> lines = lines_of(file_text(path));
  std::vector<std::vector<double>> out;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    if (lines[l].find_first_not_of(" \t") == std::string::npos)
      continue;
    out.push_back(numbers(lines[l], path, l + 1));
    if (out.back().size() != columns)
      throw FileError("'" + path.string() + "' line " + std::to_string(l + 1) + ": " +
                      std::to_string(out.back().size()) + " numbers, expected " +
                      std::to_string(columns));
  }
  if (out.size() != rows)
    throw FileError("'" + path.string() + "': " + std::to_string(out.size()) +
                    " rows, expected one per morphology (" + std::to_string(rows) + ")");
  return out;
}

}  // namespace

void write_lsdem_morphologies(const AvatarSet& avatars, const std::filesystem::path& directory,
                              double voxel_size, Progress progress) {
  if (!(voxel_size > 0) || !std::isfinite(voxel_size))
    throw ParameterError("LS-DEM export: voxel size " + std::to_string(voxel_size * 1e3) +
                         " mm; expected a positive size");
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec)
    throw FileError("'" + directory.string() + "': cannot create directory: " + ec.message());
  progress.begin_step("writing LS-DEM morphologies");
  std::string positions, rotations, ids;
  for (std::size_t a = 0; a < avatars.size(); ++a) {
    const AvatarView v = avatars.view(a);
    // Resample onto one cell per voxel over the same box.
    avatar::LevelSetGrid grid;
    grid.spacing = voxel_size;
    grid.origin = v.grid_origin;
    for (int d = 0; d < 3; ++d)
      grid.dims[d] = static_cast<std::int64_t>(std::floor(
                         double(v.grid_dims[d] - 1) * v.grid_spacing / voxel_size + 1e-9)) +
                     1;
    const avatar::LevelSetRef source = avatar::LevelSetRef::of(v);
    std::string out;
    append_number(out, v.mass);
    out += '\n';
    for (int d = 0; d < 3; ++d) {
      append_number(out, v.principal_inertia[d] / (voxel_size * voxel_size));
      out += d < 2 ? ' ' : '\n';
    }
    for (int d = 0; d < 3; ++d) {
      append_number(out, -v.grid_origin[d] / voxel_size);
      out += d < 2 ? ' ' : '\n';
    }
    out += std::to_string(v.nodes.size()) + '\n';
    for (std::size_t n = 0; n < v.nodes.size(); ++n)
      for (int d = 0; d < 3; ++d) {
        append_number(out, v.nodes[n][d] / voxel_size);
        out += n + 1 < v.nodes.size() || d < 2 ? ' ' : '\n';
      }
    if (v.nodes.empty())
      out += '\n';
    append_number(out, v.bounding_radius / voxel_size);
    out += '\n';
    out += std::to_string(grid.dims[0]) + ' ' + std::to_string(grid.dims[1]) + ' ' +
           std::to_string(grid.dims[2]) + '\n';
    const std::int64_t count = grid.dims[0] * grid.dims[1] * grid.dims[2];
    std::int64_t written = 0;
    for (std::int64_t k = 0; k < grid.dims[2]; ++k)
      for (std::int64_t j = 0; j < grid.dims[1]; ++j)
        for (std::int64_t i = 0; i < grid.dims[0]; ++i) {
          // Clamped into the source box against rounding at its far faces.
          const std::int64_t ijk[3] = {i, j, k};
          Vec3 p{};
          for (int d = 0; d < 3; ++d)
            p[d] = std::min(grid.origin[d] + voxel_size * double(ijk[d]),
                            v.grid_origin[d] + v.grid_spacing * double(v.grid_dims[d] - 1));
          const avatar::LevelSetSample s = avatar::sample(source, p);
          append_number(out, s.phi / voxel_size);
          out += ++written < count ? ' ' : '\n';
        }
    write_file_atomically(directory / ("morph_" + std::to_string(a + 1) + ".dat"), out);
    for (int d = 0; d < 3; ++d) {
      append_number(positions, v.center_of_mass[d] / voxel_size);
      positions += d < 2 ? ' ' : '\n';
    }
    for (int d = 0; d < 4; ++d) {
      append_number(rotations, v.orientation[d]);
      rotations += d < 3 ? ' ' : '\n';
    }
    ids += std::to_string(v.grain_id) + '\n';
    if ((a & 63) == 0) {
      progress.update(double(a) / double(avatars.size()));
      progress.check_cancelled();
    }
  }
  write_file_atomically(directory / "positions.dat", positions);
  write_file_atomically(directory / "rotations.dat", rotations);
  write_file_atomically(directory / "grain_ids.dat", ids);
  char readme[512];
  std::snprintf(readme, sizeof readme,
                "Caltech LS-DEM morphologies written by Burrow.\n"
                "voxel_size_mm = %.9g\n"
                "Lengths are in voxels of that size, masses in kg, inertia in kg*voxel^2.\n"
                "morph_<k>.dat is row k of positions.dat (centre of mass, voxels), "
                "rotations.dat (w x y z, principal frame to world) and grain_ids.dat.\n",
                voxel_size * 1e3);
  write_file_atomically(directory / "README.txt", readme);
  progress.update(1.0);
}

AvatarSet read_lsdem_morphologies(const std::filesystem::path& directory, double voxel_size,
                                  Progress progress) {
  if (!(voxel_size > 0) || !std::isfinite(voxel_size))
    throw ParameterError("LS-DEM import: voxel size " + std::to_string(voxel_size * 1e3) +
                         " mm; expected a positive size");
  if (!std::filesystem::is_directory(directory))
    throw FileError("'" + directory.string() + "': not a directory of LS-DEM morphologies");
  std::size_t count = 0;
  while (std::filesystem::exists(directory / ("morph_" + std::to_string(count + 1) + ".dat")))
    ++count;
  if (count == 0)
    throw FileError("'" + directory.string() + "': no morph_1.dat (LS-DEM morphology files)");
  const auto positions = optional_table(directory / "positions.dat", count, 3);
  const auto rotations = optional_table(directory / "rotations.dat", count, 4);
  const auto ids = optional_table(directory / "grain_ids.dat", count, 1);
  progress.begin_step("reading LS-DEM morphologies");
  AvatarSet set;
  for (std::size_t k = 0; k < count; ++k) {
    const auto path = directory / ("morph_" + std::to_string(k + 1) + ".dat");
    const std::vector<std::string> lines = lines_of(file_text(path));
    const double mass = expect_count(lines, 0, 1, path, "mass")[0];
    if (!(mass > 0))
      throw FileError("'" + path.string() + "' line 1: mass " + std::to_string(mass) +
                      "; expected a positive mass (kg)");
    const auto inertia = expect_count(lines, 1, 3, path, "principal moments of inertia");
    const auto cm = expect_count(lines, 2, 3, path, "centre of mass in grid coordinates");
    const auto n_nodes = expect_count(lines, 3, 1, path, "number of nodes")[0];
    if (!(n_nodes >= 0) || n_nodes != std::floor(n_nodes))
      throw FileError("'" + path.string() + "' line 4: node count " + std::to_string(n_nodes) +
                      "; expected a whole number");
    const auto node_values =
        expect_count(lines, 4, 3 * static_cast<std::size_t>(n_nodes), path, "nodes");
    (void)expect_count(lines, 5, 1, path, "bounding radius");
    const auto dims_values = expect_count(lines, 6, 3, path, "grid dimensions");
    Index3 dims{};
    for (int d = 0; d < 3; ++d) {
      if (!(dims_values[d] >= 2) || dims_values[d] != std::floor(dims_values[d]) ||
          dims_values[d] > 1e5)
        throw FileError("'" + path.string() + "' line 7: grid dimension " +
                        std::to_string(dims_values[d]) + "; expected a whole number ≥ 2");
      dims[d] = static_cast<std::int64_t>(dims_values[d]);
    }
    const auto phi_values = expect_count(
        lines, 7, static_cast<std::size_t>(dims[0] * dims[1] * dims[2]), path, "level set");
    std::vector<float> phi(phi_values.size());
    for (std::size_t i = 0; i < phi.size(); ++i)
      phi[i] = static_cast<float>(phi_values[i] * voxel_size);
    std::vector<std::array<float, 3>> nodes(static_cast<std::size_t>(n_nodes));
    for (std::size_t n = 0; n < nodes.size(); ++n)
      for (int d = 0; d < 3; ++d)
        nodes[n][d] = static_cast<float>(node_values[3 * n + d] * voxel_size);
    const Vec3 origin{-cm[0] * voxel_size, -cm[1] * voxel_size, -cm[2] * voxel_size};
    const Vec3 com = positions.empty()
                         ? Vec3{0, 0, 0}
                         : Vec3{positions[k][0] * voxel_size, positions[k][1] * voxel_size,
                                positions[k][2] * voxel_size};
    Quat q{1, 0, 0, 0};
    if (!rotations.empty()) {
      const double norm =
          std::sqrt(rotations[k][0] * rotations[k][0] + rotations[k][1] * rotations[k][1] +
                    rotations[k][2] * rotations[k][2] + rotations[k][3] * rotations[k][3]);
      if (!(norm > 0.5 && norm < 2))
        throw FileError("'" + (directory / "rotations.dat").string() + "' line " +
                        std::to_string(k + 1) + ": not a unit quaternion (norm " +
                        std::to_string(norm) + ")");
      for (int d = 0; d < 4; ++d)
        q[d] = rotations[k][d] / norm;
    }
    const auto id =
        ids.empty() ? static_cast<std::uint32_t>(k + 1) : static_cast<std::uint32_t>(ids[k][0]);
    set.append(id, dims, voxel_size, origin, phi, nodes, mass, com,
               {inertia[0] * voxel_size * voxel_size, inertia[1] * voxel_size * voxel_size,
                inertia[2] * voxel_size * voxel_size},
               q);
    if ((k & 63) == 0) {
      progress.update(double(k) / double(count));
      progress.check_cancelled();
    }
  }
  progress.update(1.0);
  return set;
}

Project project_from_avatars(AvatarSet avatars) {
  Project project;
  project.avatars = std::move(avatars);
  GrainTable& g = project.grains;
  g.resize(project.avatars.size());
  const double density = project.parameters.dem.density;
  for (std::size_t a = 0; a < project.avatars.size(); ++a) {
    const AvatarView v = project.avatars.view(a);
    g.id[a] = v.grain_id;
    g.volume[a] = v.mass / density;
    g.centroid[a] = v.center_of_mass;
    g.principal_inertia[a] = v.principal_inertia;
    g.orientation[a] = v.orientation;
    g.radius[a] = v.bounding_radius;
    g.equivalent_radius[a] = std::cbrt(3 * g.volume[a] / (4 * std::numbers::pi));
  }
  project.excavation.removal_frame.assign(g.size(), Excavation::never_removed);
  project.excavation.moved.assign(g.size(), 0);
  return project;
}

}  // namespace burrow::io
