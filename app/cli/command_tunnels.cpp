// tunnels: find and measure the tunnels of a project's removal data; knots: edit them.

#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "burrow/error.h"
#include "burrow/io/project_file.h"
#include "burrow/io/removal_import.h"
#include "burrow/params/parameters_io.h"
#include "burrow/tunnel/knot_edit.h"
#include "burrow/tunnel/statistics.h"
#include "burrow/tunnel/tunnels.h"
#include "commands.h"
#include "output_guard.h"
#include "project_update.h"
#include "terminal_progress.h"

namespace burrow::cli {

namespace {

nlohmann::json tunnels_json(const Project& p) {
  nlohmann::json list = nlohmann::json::array();
  for (const Tunnel& t : p.tunnels) {
    nlohmann::json points = nlohmann::json::array();
    for (const TunnelSample& s : t.samples)
      points.push_back({{"s_mm", s.arc_length * 1e3},
                        {"x", s.position[0] * 1e3},
                        {"y", s.position[1] * 1e3},
                        {"z", s.position[2] * 1e3},
                        {"digging_angle_deg", s.digging_angle * 180 / std::numbers::pi},
                        {"radius_mm", s.radius * 1e3},
                        {"moment_radius_mm", s.moment_radius * 1e3},
                        {"wall_radius_mm", s.wall_radius * 1e3},
                        {"surface_grains", s.surface_grain_count},
                        {"aspect_ratio", s.aspect_ratio}});
    nlohmann::json segments = nlohmann::json::array();
    for (const TunnelSegment& g : t.segments)
      segments.push_back({{"start_mm", g.start_arc_length * 1e3},
                          {"end_mm", g.end_arc_length * 1e3},
                          {"length_mm", (g.end_arc_length - g.start_arc_length) * 1e3},
                          {"digging_angle_deg", g.digging_angle * 180 / std::numbers::pi},
                          {"max_deviation_mm", g.max_deviation * 1e3}});
    nlohmann::json knots = nlohmann::json::array();
    for (const Vec3& k : t.knots)
      knots.push_back({k[0] * 1e3, k[1] * 1e3, k[2] * 1e3});
    const std::size_t frames = t.surface_offsets.size() - 1;
    list.push_back({{"id", t.id},
                    {"length_mm", t.samples.empty() ? 0.0 : t.samples.back().arc_length * 1e3},
                    {"knots_mm", knots},
                    {"surface_grains_last_frame",
                     frames > 0 ? t.surface_offsets[frames] - t.surface_offsets[frames - 1] : 0},
                    {"segments", segments},
                    {"points", points}});
  }
  return {{"tunnels", list}};
}

nlohmann::json distribution_json(const tunnel::Distribution& d, double scale) {
  return {{"count", d.count},
          {"mean", d.mean * scale},
          {"p10", d.p10 * scale},
          {"median", d.median * scale},
          {"p90", d.p90 * scale}};
}

nlohmann::json statistics_json(const tunnel::TunnelStatistics& s) {
  constexpr double deg = 180 / std::numbers::pi;
  nlohmann::json tunnels = nlohmann::json::array();
  for (const tunnel::TunnelSummary& t : s.tunnels) {
    nlohmann::json angles = nlohmann::json::array();
    for (const double a : t.segment_angles)
      angles.push_back(a * deg);
    tunnels.push_back({{"id", t.id},
                       {"length_mm", t.length * 1e3},
                       {"removed_grains", t.removed_grains},
                       {"removed_volume_mm3", t.removed_volume * 1e9},
                       {"digging_angle_deg", distribution_json(t.digging_angle, deg)},
                       {"radius_mm", distribution_json(t.radius, 1e3)},
                       {"moment_radius_mm", distribution_json(t.moment_radius, 1e3)},
                       {"wall_radius_mm", distribution_json(t.wall_radius, 1e3)},
                       {"tube_radius_mm", t.tube_radius * 1e3},
                       {"segment_angles_deg", angles}});
  }
  nlohmann::json ks = nullptr;
  if (s.volumes_known && s.removed > 0 && s.kept > 0)
    ks = {{"statistic", s.volume_ks.statistic},
          {"p_value", s.volume_ks.p_value},
          {"exact", s.volume_ks.exact},
          {"median_removed_volume_mm3", s.median_removed_volume * 1e9},
          {"median_kept_volume_mm3", s.median_kept_volume * 1e9}};
  return {{"removed_grains", s.removed},
          {"kept_grains", s.kept},
          {"volumes_known", s.volumes_known},
          {"volume_ks", ks},
          {"digging_angle_deg", distribution_json(s.digging_angle, deg)},
          {"radius_mm", distribution_json(s.radius, 1e3)},
          {"moment_radius_mm", distribution_json(s.moment_radius, 1e3)},
          {"wall_radius_mm", distribution_json(s.wall_radius, 1e3)},
          {"tube_radius_mm", distribution_json(s.tube_radius, 1e3)},
          {"tunnels", tunnels}};
}

void print_summary(const Project& p) {
  const std::vector<double> tubes =
      tunnel::tube_radii(p.tunnels, p.grains, p.excavation, p.parameters.tunnel);
  for (std::size_t k = 0; k < p.tunnels.size(); ++k) {
    const Tunnel& t = p.tunnels[k];
    double angle = 0, radius = 0, wall = 0;
    std::size_t walls = 0;
    for (const TunnelSample& s : t.samples) {
      angle += s.digging_angle;
      radius += s.radius;
      if (s.wall_radius > 0) {
        wall += s.wall_radius;
        ++walls;
      }
    }
    const double n = double(std::max<std::size_t>(1, t.samples.size()));
    std::cout << "tunnel " << t.id << ": " << t.samples.back().arc_length * 1e3
              << " mm, mean digging angle " << angle / n * 180 / std::numbers::pi
              << " deg, mean radius " << radius / n * 1e3 << " mm (hull), "
              << wall / double(std::max<std::size_t>(1, walls)) * 1e3 << " mm (wall), "
              << tubes[k] * 1e3 << " mm (tube), " << t.knots.size() << " knots\n";
  }
}

}  // namespace

Command add_tunnels_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("tunnels", "find and measure the tunnels of removal data");
  struct Options {
    std::string project, removed, out, params;
    double voxel_size_mm = 0;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--project", o->project, "a project with removal frames (track or import)");
  cmd->add_option("--params", o->params, "TOML parameters (tunnel.*) to use and store");
  cmd->add_option("--removed", o->removed, "or: removal data as CSV id,x,y,z,removed_scan");
  cmd->add_option("--voxel-size", o->voxel_size_mm, "voxel size in mm of --removed coordinates");
  cmd->add_option("--out", o->out, "the project to write (default: --project itself)");
  cmd->add_flag("--json", o->json, "print the tunnels as JSON (mm and degrees)");
  return {
      cmd, [o, &global] {
        if (o->project.empty() == o->removed.empty())
          throw ParameterError("tunnels: give --project P or --removed FILE.csv");
        if (!o->removed.empty() && o->out.empty())
          throw ParameterError("tunnels: --removed needs --out P.burrow");
        if (!o->removed.empty() && !(o->voxel_size_mm > 0))
          throw ParameterError("tunnels: --removed needs --voxel-size MM (positive)");
        const std::string out = o->out.empty() ? o->project : o->out;
        refuse_overwriting("tunnels", {{"--removed", o->removed}, {"--params", o->params}},
                           {{"--out", out}});
        const ProjectUpdate update("tunnels", out);
        TerminalProgress sink(global.verbosity(), CancelToken{});
        Progress progress = sink.progress();
        const auto started = std::chrono::steady_clock::now();
        Project p;
        std::string input;
        if (!o->removed.empty()) {
          p = io::project_from_removals(io::read_removal_csv(o->removed, o->voxel_size_mm * 1e-3));
          p.name = std::filesystem::path(o->removed).stem().string();
          input = std::filesystem::absolute(o->removed).string() + " (removal data)";
          p.set_provenance(make_provenance("track", p.parameters, {input}));
        } else {
          p = io::load_project(o->project, progress.sub_range(0, 0.3));
          input = "stage:track";
        }
        if (!o->params.empty())
          p.parameters = load_parameters(o->params);
        progress.begin_step("finding tunnels");
        tunnel::DetectionReport report;
        p.tunnels = tunnel::detect_tunnels(p.grains, p.excavation, p.parameters.tunnel, &report);
        p.set_provenance(make_provenance("tunnels", p.parameters, {input}));
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        update.save(p, progress.sub_range(0.8, 1));
        sink.finish();
        if (o->json) {
          nlohmann::json j = tunnels_json(p);
          j["removed_grains"] = report.removed_grains;
          j["clusters"] = report.clusters;
          j["unassigned_grains"] = report.unassigned;
          j["seconds"] = seconds;
          j["statistics"] = statistics_json(tunnel::tunnel_statistics(p));
          std::cout << j.dump(1) << "\n";
        } else if (global.verbosity() != Verbosity::quiet) {
          print_summary(p);
        }
        return 0;
      }};
}

Command add_knots_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("knots", "move, insert or delete a tunnel's spline knots");
  struct Options {
    std::string project;
    int tunnel = 0;
    std::vector<double> move, insert;
    int remove = -1;
    bool lock = false, unlock = false;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--project", o->project, "the project (saved in place)")->required();
  cmd->add_option("--tunnel", o->tunnel, "tunnel id")->required();
  cmd->add_option("--move", o->move, "K X Y Z: move knot K (from 0) to X Y Z (mm)")->expected(4);
  cmd->add_option("--insert", o->insert, "K X Y Z: insert a knot before knot K")->expected(4);
  CLI::Option* remove =
      cmd->add_option("--delete", o->remove, "K: delete knot K (at least 4 remain)");
  cmd->add_flag("--lock", o->lock, "lock the tunnel: knot edits are refused until --unlock");
  cmd->add_flag("--unlock", o->unlock, "unlock the tunnel");
  cmd->add_flag("--json", o->json, "print the re-derived tunnel as JSON");
  return {
      cmd, [o, remove, &global] {
        const bool deleting = remove->count() > 0;
        const int edits = (o->move.empty() ? 0 : 1) + (o->insert.empty() ? 0 : 1) +
                          (deleting ? 1 : 0) + (o->lock ? 1 : 0) + (o->unlock ? 1 : 0);
        if (edits == 0)
          throw ParameterError("knots: give one of --move, --insert, --delete, --lock, --unlock");
        if (edits > 1)
          throw ParameterError(
              "knots: give one edit at a time; --move, --insert, --delete, --lock and --unlock "
              "were given " +
              std::to_string(edits) + " together");
        const ProjectUpdate update("knots", o->project);
        Project p = io::load_project(o->project);
        auto it = std::find_if(p.tunnels.begin(), p.tunnels.end(),
                               [&](const Tunnel& t) { return t.id == o->tunnel; });
        if (it == p.tunnels.end())
          throw ParameterError("knots: '" + o->project + "' has no tunnel " +
                               std::to_string(o->tunnel) + " (burrow-cli tunnels lists them)");
        Tunnel& t = *it;
        const auto& values = o->move.empty() ? o->insert : o->move;
        tunnel::KnotEdit edit;
        if (o->lock || o->unlock) {
          edit.kind = o->lock ? tunnel::KnotEdit::Kind::lock : tunnel::KnotEdit::Kind::unlock;
        } else {
          edit.kind = !o->move.empty()     ? tunnel::KnotEdit::Kind::move
                      : !o->insert.empty() ? tunnel::KnotEdit::Kind::insert
                                           : tunnel::KnotEdit::Kind::remove;
          const double k = deleting ? o->remove : values[0];
          if (k < 0 || k != std::floor(k))
            throw ParameterError("knots: knot " + std::to_string(k) +
                                 " is not a knot index (0, 1, 2, ...)");
          edit.knot = static_cast<std::size_t>(k);
          if (!values.empty())
            edit.position = {values[1] * 1e-3, values[2] * 1e-3, values[3] * 1e-3};
        }
        tunnel::apply_knot_edit(t, edit, p.grains, p.excavation, p.parameters.tunnel);
        update.save(p);
        if (o->json) {
          Project one;
          one.tunnels = {t};
          std::cout << tunnels_json(one).dump(1) << "\n";
        } else if (global.verbosity() != Verbosity::quiet) {
          std::cout << "tunnel " << t.id << ": " << t.knots.size() << " knots, "
                    << t.samples.back().arc_length * 1e3 << " mm\n";
        }
        return 0;
      }};
}

}  // namespace burrow::cli
