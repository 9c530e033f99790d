#include "burrow/io/tunnel_export.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"

namespace burrow::io {

std::string tunnel_csv(const Tunnel& tunnel) {
  std::string out =
      "s_mm,x_mm,y_mm,z_mm,digging_angle_deg,radius_mm,aspect_ratio,moment_radius_mm,"
      "surface_grains,wall_radius_mm\n";
  char line[320];
  for (const TunnelSample& s : tunnel.samples) {
    std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%.6f,%.4f,%.6f,%.6f,%.6f,%u,%.6f\n",
                  s.arc_length * 1e3, s.position[0] * 1e3, s.position[1] * 1e3, s.position[2] * 1e3,
                  s.digging_angle * 180 / std::numbers::pi, s.radius * 1e3, s.aspect_ratio,
                  s.moment_radius * 1e3, s.surface_grain_count, s.wall_radius * 1e3);
    out += line;
  }
  return out;
}

std::string knots_json(const std::vector<Tunnel>& tunnels) {
  nlohmann::json list = nlohmann::json::array();
  for (const Tunnel& t : tunnels) {
    nlohmann::json knots = nlohmann::json::array();
    for (const Vec3& k : t.knots)
      knots.push_back({k[0] * 1e3, k[1] * 1e3, k[2] * 1e3});
    list.push_back({{"id", t.id}, {"locked", t.locked}, {"knots_mm", knots}});
  }
  return nlohmann::json{{"tunnels", list}}.dump(1) + "\n";
}

std::string tunnels_vtp(const std::vector<Tunnel>& tunnels) {
  std::size_t samples = 0, knots = 0;
  for (const Tunnel& t : tunnels) {
    samples += t.samples.size();
    knots += t.knots.size();
  }
  const std::size_t points = samples + knots;
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
      "byte_order=\"LittleEndian\">\n  <PolyData>\n";
  char line[256];
  std::snprintf(line, sizeof line,
                "    <Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"%zu\" NumberOfLines=\"%zu\" "
                "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                points, knots, tunnels.size());
  out += line;
  // Point data, samples of every tunnel first, then every knot.
  const auto array = [&](const char* type, const char* name, auto value_of_sample,
                         auto value_of_knot) {
    out += std::string("        <DataArray type=\"") + type + "\" Name=\"" + name +
           "\" format=\"ascii\">\n";
    for (const Tunnel& t : tunnels)
      for (const TunnelSample& s : t.samples)
        out += std::to_string(value_of_sample(t, s)) + " ";
    for (const Tunnel& t : tunnels)
      for (std::size_t k = 0; k < t.knots.size(); ++k)
        out += std::to_string(value_of_knot(t)) + " ";
    out += "\n        </DataArray>\n";
  };
  out += "      <PointData Scalars=\"digging_angle_deg\">\n";
  array(
      "Int32", "tunnel_id", [](const Tunnel& t, const TunnelSample&) { return t.id; },
      [](const Tunnel& t) { return t.id; });
  array(
      "UInt8", "is_knot", [](const Tunnel&, const TunnelSample&) { return 0; },
      [](const Tunnel&) { return 1; });
  array(
      "Float64", "arc_length_m", [](const Tunnel&, const TunnelSample& s) { return s.arc_length; },
      [](const Tunnel&) { return 0.0; });
  array(
      "Float64", "digging_angle_deg",
      [](const Tunnel&, const TunnelSample& s) { return s.digging_angle * 180 / std::numbers::pi; },
      [](const Tunnel&) { return 0.0; });
  array(
      "Float64", "radius_m", [](const Tunnel&, const TunnelSample& s) { return s.radius; },
      [](const Tunnel&) { return 0.0; });
  array(
      "Float64", "moment_radius_m",
      [](const Tunnel&, const TunnelSample& s) { return s.moment_radius; },
      [](const Tunnel&) { return 0.0; });
  array(
      "Float64", "wall_radius_m",
      [](const Tunnel&, const TunnelSample& s) { return s.wall_radius; },
      [](const Tunnel&) { return 0.0; });
  array(
      "Float64", "aspect_ratio",
      [](const Tunnel&, const TunnelSample& s) { return s.aspect_ratio; },
      [](const Tunnel&) { return 0.0; });
  out +=
      "      </PointData>\n      <Points>\n        <DataArray type=\"Float64\" "
      "NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Tunnel& t : tunnels)
    for (const TunnelSample& s : t.samples) {
      std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", s.position[0], s.position[1],
                    s.position[2]);
      out += line;
    }
  for (const Tunnel& t : tunnels)
    for (const Vec3& k : t.knots) {
      std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", k[0], k[1], k[2]);
      out += line;
    }
  out += "        </DataArray>\n      </Points>\n";
  // Verts: one per knot; Lines: one polyline per tunnel.
  out +=
      "      <Verts>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < knots; ++k)
    out += std::to_string(samples + k) + " ";
  out +=
      "\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
      "format=\"ascii\">\n";
  for (std::size_t k = 1; k <= knots; ++k)
    out += std::to_string(k) + " ";
  out += "\n        </DataArray>\n      </Verts>\n";
  out +=
      "      <Lines>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t p = 0; p < samples; ++p)
    out += std::to_string(p) + " ";
  out +=
      "\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
      "format=\"ascii\">\n";
  std::size_t end = 0;
  for (const Tunnel& t : tunnels) {
    end += t.samples.size();
    out += std::to_string(end) + " ";
  }
  out += "\n        </DataArray>\n      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  return out;
}

void write_tunnel_csvs(const std::vector<Tunnel>& tunnels, const std::filesystem::path& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec)
    throw FileError("'" + directory.string() + "': cannot create directory: " + ec.message());
  for (const Tunnel& t : tunnels)
    write_file_atomically(directory / ("tunnel_" + std::to_string(t.id) + ".csv"), tunnel_csv(t));
}

}  // namespace burrow::io
