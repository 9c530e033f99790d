// segment: from a scan to a project with one row per grain (and optionally the labels).

#include <unistd.h>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "burrow/error.h"
#include "burrow/io/project_file.h"
#include "burrow/io/scan_slabs.h"
#include "burrow/io/volume_io.h"
#include "burrow/params/parameters_io.h"
#include "burrow/segment/container_detection.h"
#include "burrow/segment/grain_stage.h"
#include "burrow/version.h"
#include "commands.h"
#include "output_guard.h"
#include "project_update.h"

namespace burrow::cli {

namespace {

double mean_coordination(const GrainTable& grains) {
  double sum = 0;
  for (const std::uint32_t c : grains.coordination)
    sum += c;
  return grains.size() > 0 ? sum / double(grains.size()) : 0;
}

}  // namespace

Command add_segment_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand("segment", "segment the grains of a scan into a new project");
  struct Options {
    std::string scan, params, out, labels_out;
    double voxel_size_mm = 0;
    std::vector<double> container_mm;
    bool json = false;
    bool no_avatars = false;
    bool detect_container = false, no_container = false;
    bool no_repair = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--scan", o->scan, "the high-resolution scan")->required();
  CLI::Option* size =
      cmd->add_option("--voxel-size", o->voxel_size_mm, "voxel size in mm (overrides metadata)");
  cmd->add_option("--params", o->params, "TOML parameters (burrow-cli params)");
  cmd->add_option(
         "--container", o->container_mm,
         "the frustum in the scan's frame, mm: X Y Z (centre of the bottom) R_BOTTOM R_TOP HEIGHT")
      ->expected(6);
  cmd->add_flag("--detect-container", o->detect_container,
                "find the container in the scan, and fail when there is none (by default it "
                "is looked for, and a scan without one is segmented without)");
  cmd->add_flag("--no-container", o->no_container,
                "do not look for a container (the sand fills the scan; simulate needs one)");
  cmd->add_option("--out", o->out, "the project to write (.burrow)")->required();
  cmd->add_option("--labels-out", o->labels_out, "also write the labels (uint32 volume)");
  cmd->add_flag("--no-avatars", o->no_avatars, "segment and measure only (no level sets)");
  cmd->add_flag("--no-repair", o->no_repair,
                "report grains cut in two or merged, but leave the labels as they are");
  cmd->add_flag("--json", o->json, "print a summary as JSON");
  return {
      cmd, [o, size, &global] {
        refuse_overwriting("segment", {{"--scan", o->scan}, {"--params", o->params}},
                           {{"--out", o->out}, {"--labels-out", o->labels_out}});
        const ProjectUpdate update("segment", o->out);
        const Parameters parameters = o->params.empty() ? Parameters{} : load_parameters(o->params);
        io::ReadOptions read;
        if (size->count() > 0)
          read.voxel_size_mm = o->voxel_size_mm;
        TerminalProgress sink(global.verbosity(), CancelToken{});
        Progress progress = sink.progress();
        const auto started = std::chrono::steady_clock::now();
        // Streamed: every pass of the stage reads the slices it needs, so the scan is never held
        // beside the labels (the paper's 1.9e9 voxels are 3.8 GB of uint16).
        const Volume scan = io::open_scan(o->scan, read);
        // The labels (4 bytes a voxel) and the slabs' budget are what stays in memory; more
        // than the machine has would end in swapping or the out-of-memory killer, hours in.
        {
          const double labels_gb = 4e-9 * double(scan.voxel_count());
          const double needed_gb = labels_gb + parameters.segmentation.block_memory_gb;
          const double machine_gb =
              1e-9 * double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
          if (machine_gb > 0 && needed_gb > 0.9 * machine_gb)
            std::cerr << "burrow: warning: '" << o->scan << "': its labels (" << std::fixed
                      << std::setprecision(1) << labels_gb
                      << " GB) and segmentation.block_memory_gb ("
                      << parameters.segmentation.block_memory_gb << " GB) need about " << needed_gb
                      << " GB; this machine has " << machine_gb
                      << " GB: lower block_memory_gb (the labels do not depend on it)\n"
                      << std::defaultfloat;
        }
        if (int(o->detect_container) + int(o->no_container) + int(!o->container_mm.empty()) > 1)
          throw ParameterError(
              "segment: --container, --detect-container and --no-container go one at a time");
        // The container is found by default: the sand's wall is in every scan of the
        // method, and simulate needs it.
        const bool find_container = o->container_mm.empty() && !o->no_container;
        Container container;
        if (!o->container_mm.empty()) {
          const auto& c = o->container_mm;
          container = {
              {c[0] * 1e-3, c[1] * 1e-3, c[2] * 1e-3}, c[3] * 1e-3, c[4] * 1e-3, c[5] * 1e-3};
          for (double v : c)
            if (!std::isfinite(v) || std::abs(v) > 1e4)
              throw ParameterError("segment: --container " + std::to_string(v) +
                                   "; expected six finite lengths in mm (X Y Z of the floor's "
                                   "centre, bottom radius, top radius, height), within 10 m");
          if (!(container.bottom_radius > 0 && container.top_radius > 0 && container.height > 0)) {
            throw ParameterError("segment: --container radii and height must be positive (mm)");
          }
        }
        segment::GrainStageResult stage =
            segment::run_grain_stage(scan, parameters, container,
                                     {.build_avatars = !o->no_avatars,
                                      .repair_labels = !o->no_repair,
                                      .detect_container = find_container,
                                      .container_optional = !o->detect_container},
                                     progress.sub_range(0.0, 0.95));
        container = stage.container;
        nlohmann::json detected;
        if (!stage.container_note.empty())
          std::cerr << "burrow: warning: no container found (" << stage.container_note
                    << "); segmented without one: simulate needs one (--container X Y Z R0 R1 "
                       "H)\n";
        const bool found = find_container && stage.container_note.empty();
        if (found) {
          const segment::ContainerDetection& d = stage.detection;
          const Container& c = container;
          detected = {{"axis_center_mm",
                       {c.axis_center[0] * 1e3, c.axis_center[1] * 1e3, c.axis_center[2] * 1e3}},
                      {"bottom_radius_mm", c.bottom_radius * 1e3},
                      {"top_radius_mm", c.top_radius * 1e3},
                      {"height_mm", c.height * 1e3},
                      {"slices", d.slices},
                      {"rms_residual_mm", d.rms_residual * 1e3}};
          if (global.verbosity() != Verbosity::quiet && !o->json)
            std::cout << "container: axis (" << c.axis_center[0] * 1e3 << ", "
                      << c.axis_center[1] * 1e3 << ") mm, floor at " << c.axis_center[2] * 1e3
                      << " mm, radius " << c.bottom_radius * 1e3 << " → " << c.top_radius * 1e3
                      << " mm over " << c.height * 1e3 << " mm\n";
        }
        const segment::SegmentationResult& result = stage.segmentation;
        if (!o->labels_out.empty())
          io::write_volume(result.labels, o->labels_out, {}, progress.sub_range(0.95, 0.98));
        const auto markers = result.markers, specks = result.specks_removed;
        const auto blocks = result.blocks, block_conflicts = result.block_conflict_voxels;
        const auto block_reruns = result.block_reruns;
        const double noise_sigma = stage.denoise_noise_sigma, denoise_h = stage.denoise_h;
        const auto peaks = result.peaks;
        const double solid_fraction = result.solid_fraction;
        const std::size_t avatars_failed = stage.avatars_failed;
        const std::size_t contracted = stage.contraction.contracted.size();
        nlohmann::json repair{{"repaired", !o->no_repair},
                              {"cut_pairs", nlohmann::json::array()},
                              {"merged_labels", stage.repair.split},
                              {"unresolved_suspects", stage.repair.unresolved},
                              {"labels_before", stage.repair.labels_before},
                              {"labels_after", stage.repair.labels_after}};
        for (const auto& pair : stage.repair.merged)
          repair["cut_pairs"].push_back({pair[0], pair[1]});
        const std::size_t stage_repair_cut = stage.repair.merged.size();
        const std::size_t stage_repair_split = stage.repair.split.size();
        const std::size_t stage_repair_unresolved = stage.repair.unresolved.size();
        const double worst_overlap = stage.contraction.worst_overlap_before;

        const Project project =
            segment::make_segmented_project(std::move(stage), scan, o->scan, parameters, container);
        update.save(project, progress.sub_range(0.98, 1.0));
        sink.finish();
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        nlohmann::json j{{"project", o->out},
                         {"grains", project.grains.size()},
                         {"markers", markers},
                         {"specks_removed", specks},
                         {"blocks", blocks},
                         {"block_conflict_voxels", block_conflicts},
                         {"block_reruns", block_reruns},
                         {"pore_peak", peaks.pore},
                         {"solid_peak", peaks.solid},
                         {"solid_fraction", solid_fraction},
                         {"contacts", project.contacts.size()},
                         {"mean_coordination", mean_coordination(project.grains)},
                         {"avatars", project.avatars.size()},
                         {"avatars_failed", avatars_failed},
                         {"contracted", contracted},
                         {"worst_overlap_mm", worst_overlap * 1e3},
                         {"seconds", seconds}};
        j["repair"] = repair;
        if (noise_sigma > 0)
          j["denoise"] = {{"noise_sigma", noise_sigma}, {"h", denoise_h}};
        if (found)
          j["container"] = detected;
        if (project.porosity.measured())
          j["porosity"] = {{"bulk", project.porosity.bulk},
                           {"window_mm", project.porosity.window * 1e3},
                           {"windows", project.porosity.porosity.size()},
                           {"sand_top_z_mm", project.porosity.sand_top_z * 1e3}};
        if (o->json) {
          std::cout << j.dump(2) << "\n";
        } else if (global.verbosity() != Verbosity::quiet) {
          if (stage_repair_cut > 0 || stage_repair_split > 0 || stage_repair_unresolved > 0)
            std::cout << (o->no_repair ? "found (not repaired): " : "repaired: ")
                      << stage_repair_cut << " pairs of labels that are one grain cut in two, "
                      << stage_repair_split << " labels holding several grains"
                      << (stage_repair_unresolved > 0
                              ? ", " + std::to_string(stage_repair_unresolved) +
                                    " suspects left as they are"
                              : std::string{})
                      << "\n";
          if (blocks > 1)
            std::cout << "watershed in " << blocks << " blocks of z slices\n";
          std::cout << "wrote " << o->out << ": " << project.grains.size() << " grains, "
                    << project.avatars.size() << " avatars (" << contracted << " contracted), "
                    << project.contacts.size() << " contacts in " << seconds << " s\n";
        }
        return 0;
      }};
}

}  // namespace burrow::cli
