#include "burrow/io/tunnel_export.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>

#include "burrow/error.h"
#include "burrow/io/atomic_file.h"

namespace burrow::io {

std::string tunnel_csv(const Tunnel& tunnel) {
  std::string out = "s_mm,x_mm,y_mm,z_mm,digging_angle_deg,radius_mm,aspect_ratio\n";
  char line[256];
  for (const TunnelSample& s : tunnel.samples) {
    std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%.6f,%.4f,%.6f,%.6f\n", s.arc_length * 1e3,
                  s.position[0] * 1e3, s.position[1] * 1e3, s.position[2] * 1e3,
                  s.digging_angle * 180 / std::numbers::pi, s.radius * 1e3, s.aspect_ratio);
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

void write_tunnel_csvs(const std::vector<Tunnel>& tunnels, const std::filesystem::path& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec)
    throw FileError("'" + directory.string() + "': cannot create directory: " + ec.message());
  for (const Tunnel& t : tunnels)
    write_file_atomically(directory / ("tunnel_" + std::to_string(t.id) + ".csv"), tunnel_csv(t));
}

}  // namespace burrow::io
