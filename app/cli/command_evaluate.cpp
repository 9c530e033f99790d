// evaluate: compare what the project's stages found with a synthetic experiment's truth.

#include <iostream>
#include <nlohmann/json.hpp>

#include "burrow/analysis/evaluate.h"
#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "burrow/io/project_file.h"
#include "burrow/tunnel/tunnels.h"
#include "commands.h"
#include "output_guard.h"

namespace burrow::cli {

namespace {

nlohmann::json to_json(const analysis::SegmentationMetrics& m) {
  return {{"truth_grains", m.truth_grains},
          {"predicted_grains", m.predicted_grains},
          {"matched", m.matched},
          {"precision", m.precision},
          {"recall", m.recall},
          {"f1", m.f1},
          {"median_iou", m.median_iou},
          {"split_fraction", m.split_fraction},
          {"merged_fraction", m.merged_fraction},
          {"median_centroid_error_voxels", m.median_centroid_error_voxels},
          {"median_volume_error", m.median_volume_error}};
}

nlohmann::json to_json(const analysis::GrainMetrics& m) {
  return {{"matched_grains", m.matched_grains},
          {"mean_coordination", m.mean_coordination},
          {"truth_mean_coordination", m.truth_mean_coordination},
          {"avatars", m.avatars},
          {"matched_avatars", m.matched_avatars},
          {"median_avatar_volume_error", m.median_avatar_volume_error},
          {"median_avatar_centre_error_voxels", m.median_avatar_centre_error_voxels},
          {"median_bounding_radius_error", m.median_bounding_radius_error}};
}

nlohmann::json to_json(const analysis::RemovalMetrics& m) {
  return {{"matched_grains", m.matched_grains},
          {"truth_removed", m.truth_removed},
          {"exact_fraction", m.exact_fraction},
          {"off_by_one_fraction", m.off_by_one_fraction},
          {"missed_fraction", m.missed_fraction},
          {"false_removals", m.false_removals},
          {"false_removal_fraction", m.false_removal_fraction}};
}

nlohmann::json to_json(const analysis::TunnelMetrics& m) {
  return {{"truth_tunnels", m.truth_tunnels},
          {"project_tunnels", m.project_tunnels},
          {"found", m.found},
          {"invented", m.invented},
          {"centreline_rms_mm", m.centreline_rms_mm},
          {"digging_angle_error_deg", m.digging_angle_error_deg},
          {"radius_error", m.radius_error},
          {"moment_radius_error", m.moment_radius_error},
          {"wall_radius_error", m.wall_radius_error},
          {"tube_radius_error", m.tube_radius_error},
          {"degenerate_sections", m.degenerate_sections}};
}

}  // namespace

Command add_evaluate_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("evaluate",
                                 "compare a project's results with a synthetic experiment's truth");
  struct Options {
    std::string project, truth, labels, json;
    double grain_diameter_mm = 2.3;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--project", o->project, "the .burrow project whose stages are evaluated");
  cmd->add_option("--truth", o->truth, "truth.h5 written by burrow-cli synth")->required();
  cmd->add_option("--labels", o->labels, "a label volume to evaluate as the segmentation");
  cmd->add_option("--grain-diameter", o->grain_diameter_mm,
                  "grain diameter (mm): the tunnel match distance")
      ->capture_default_str();
  cmd->add_option("--json", o->json, "write the metrics to this file (atomically); '-' for stdout");
  return {
      cmd, [o, &global] {
        if (o->project.empty() && o->labels.empty()) {
          throw ParameterError("evaluate: give --project, --labels or both");
        }
        refuse_overwriting(
            "evaluate", {{"--truth", o->truth}, {"--project", o->project}, {"--labels", o->labels}},
            {{"--json", o->json == "-" ? std::string() : o->json}});
        const synth::ExperimentTruth truth = synth::read_truth(o->truth);
        nlohmann::json out{
            {"truth", o->truth},
            {"project", o->project.empty() ? nlohmann::json(nullptr) : nlohmann::json(o->project)},
            {"segmentation", nullptr},
            {"grains", nullptr},
            {"removal", nullptr},
            {"registration", nullptr},
            {"tunnels", nullptr}};
        if (!o->labels.empty()) {
          TerminalProgress sink(global.verbosity(), CancelToken{});
          out["segmentation"] =
              to_json(analysis::evaluate_segmentation(o->labels, o->truth, sink.progress()));
        }
        if (!o->project.empty()) {
          const Project project = io::load_project(o->project);
          if (project.grains.size() > 0)
            out["grains"] = to_json(analysis::evaluate_grains(project, truth));
          if (project.provenance_of("track") != nullptr) {
            out["removal"] =
                to_json(analysis::evaluate_removal(project.grains, project.excavation, truth));
            const analysis::RegistrationMetrics r =
                analysis::evaluate_registration(project.scans, truth);
            if (r.frames > 0)
              out["registration"] = {{"frames", r.frames},
                                     {"mean_error_voxels", r.mean_error_voxels},
                                     {"max_error_voxels", r.max_error_voxels},
                                     {"error_voxels", r.error_voxels}};
          }
          if (project.provenance_of("tunnels") != nullptr) {
            out["tunnels"] = to_json(analysis::evaluate_tunnels(
                project.tunnels, truth, o->grain_diameter_mm * 1e-3,
                tunnel::tube_radii(project.tunnels, project.grains, project.excavation,
                                   project.parameters.tunnel)));
          }
        }
        const std::string text = out.dump(2) + "\n";
        if (o->json.empty() || o->json == "-") {
          std::cout << text;
        } else {
          io::write_file_atomically(o->json, text);
        }
        return 0;
      }};
}

}  // namespace burrow::cli
