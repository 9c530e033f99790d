// track: which grains the ants removed in each frame of the time series.

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "burrow/error.h"
#include "burrow/io/project_file.h"
#include "burrow/params/parameters_io.h"
#include "burrow/track/track_stage.h"
#include "commands.h"
#include "output_guard.h"
#include "project_update.h"

namespace burrow::cli {

namespace {

double rotation_degrees(const Quat& q) {
  return 2 * std::acos(std::min(1.0, std::abs(q[0]))) * 180 / std::numbers::pi;
}

nlohmann::json frame_json(const track::TrackedFrame& f) {
  const Vec3& t = f.frame_to_reference.translation;
  return {{"index", f.index},
          {"path", f.path.string()},
          {"correlation", f.correlation},
          {"registration_retried", f.registration_retried},
          {"residual_before_refinement_voxels",
           std::isfinite(f.residual_before_refinement_voxels)
               ? nlohmann::json(f.residual_before_refinement_voxels)
               : nlohmann::json(nullptr)},
          {"residual_voxels", std::isfinite(f.residual_voxels) ? nlohmann::json(f.residual_voxels)
                                                               : nlohmann::json(nullptr)},
          {"rotation_deg", rotation_degrees(f.frame_to_reference.rotation)},
          {"translation_mm", {t[0] * 1e3, t[1] * 1e3, t[2] * 1e3}},
          {"pore_grey", f.levels.pore},
          {"solid_grey", f.levels.solid},
          {"newly_removed", f.newly_removed},
          {"grains_not_imaged", f.grains_not_imaged},
          {"seconds", f.seconds}};
}

}  // namespace

Command add_track_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("track", "find which grains are removed in each frame");
  struct Options {
    std::string project, frames, params, out;
    double voxel_size_mm = 0;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--project", o->project, "a segmented project (burrow-cli segment)")->required();
  cmd->add_option("--frames", o->frames,
                  "the low-resolution frames: a folder, or a pattern such as 'scans/frame-*.tif'")
      ->required();
  CLI::Option* size = cmd->add_option("--voxel-size", o->voxel_size_mm,
                                      "frame voxel size in mm (overrides metadata)");
  cmd->add_option("--params", o->params,
                  "TOML parameters (removal.*, normalisation.*) to use and store");
  cmd->add_option("--out", o->out, "the project to write (default: --project itself)");
  cmd->add_flag("--json", o->json, "print a per-frame report as JSON");
  return {cmd, [o, size, &global] {
            TerminalProgress sink(global.verbosity(), CancelToken{});
            Progress progress = sink.progress();
            const auto started = std::chrono::steady_clock::now();
            const std::string out = o->out.empty() ? o->project : o->out;
            refuse_overwriting("track", {{"--frames", o->frames}, {"--params", o->params}},
                               {{"--out", out}});
            const ProjectUpdate update("track", out);
            const track::FrameSeries series = track::find_frames(o->frames);
            Project project = io::load_project(o->project, progress.sub_range(0, 0.02));
            const Parameters parameters =
                o->params.empty() ? project.parameters : load_parameters(o->params);
            track::TrackOptions options;
            if (size->count() > 0) {
              if (!(o->voxel_size_mm > 0) || !std::isfinite(o->voxel_size_mm))
                throw ParameterError("track: --voxel-size " + std::to_string(o->voxel_size_mm) +
                                     "; expected a positive size in mm");
              options.voxel_size_mm = o->voxel_size_mm;
            }
            track::TrackResult result = track::run_track_stage(project, series, parameters, options,
                                                               progress.sub_range(0.02, 0.97));
            nlohmann::json j{{"project", o->out.empty() ? o->project : o->out},
                             {"grains", project.grains.size()},
                             {"removed", result.removed},
                             {"moved", result.moved},
                             {"missing_frames", result.missing_frames},
                             {"grains_as_spheres", result.grains_as_spheres},
                             {"grains_with_thin_core", result.grains_with_thin_core},
                             {"frames", nlohmann::json::array()}};
            for (const track::TrackedFrame& f : result.frames)
              j["frames"].push_back(frame_json(f));
            track::apply_track_result(project, std::move(result), parameters);
            update.save(project, progress.sub_range(0.97, 1));
            sink.finish();
            j["seconds"] =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
            if (o->json) {
              std::cout << j.dump(1) << "\n";
            } else if (global.verbosity() != Verbosity::quiet) {
              std::cout << "tracked " << j["frames"].size() << " frames";
              if (!j["missing_frames"].empty())
                std::cout << " (missing: " << j["missing_frames"].dump() << ")";
              std::cout << ": " << j["removed"] << " of " << j["grains"] << " grains removed in "
                        << j["seconds"].get<double>() << " s\n";
              for (const auto& f : j["frames"])
                std::cout << "  frame " << f["index"] << ": correlation "
                          << f["correlation"].get<double>() << ", residual " << f["residual_voxels"]
                          << " voxels, " << f["newly_removed"] << " removed\n";
            }
            return 0;
          }};
}

}  // namespace burrow::cli
