#pragma once
// Tunnels for spreadsheets and scripts: one CSV per tunnel, and the knots as JSON
// (docs/file-format.md "Tunnel exports").

#include <filesystem>
#include <string>

#include "burrow/model/project.h"

namespace burrow::io {

/// One row per sample of `tunnel`, mm and degrees: s_mm, x_mm, y_mm, z_mm,
/// digging_angle_deg, radius_mm, aspect_ratio, moment_radius_mm, surface_grains.
[[nodiscard]] std::string tunnel_csv(const Tunnel& tunnel);

/// {"tunnels": [{"id", "locked", "knots_mm": [[x, y, z], …]}, …]}: what a person edited,
/// to keep or to load elsewhere.
[[nodiscard]] std::string knots_json(const std::vector<Tunnel>& tunnels);

/// The splines as VTK PolyData (ASCII .vtp, metres like the avatar VTP): one polyline per
/// tunnel through its samples and one vertex per knot; point data tunnel_id, is_knot,
/// arc_length_m, digging_angle_deg, radius_m, moment_radius_m, aspect_ratio (0 at knots).
[[nodiscard]] std::string tunnels_vtp(const std::vector<Tunnel>& tunnels);

/// Writes tunnel_<id>.csv for every tunnel into `directory` (created if missing), each
/// atomically. Throws FileError naming the path.
void write_tunnel_csvs(const std::vector<Tunnel>& tunnels, const std::filesystem::path& directory);

}  // namespace burrow::io
