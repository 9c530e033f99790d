#include "burrow/segment/grain_stage.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "burrow/avatar/build_avatars.h"
#include "burrow/error.h"
#include "burrow/io/scan_slabs.h"
#include "burrow/segment/denoise.h"
#include "burrow/segment/label_contacts.h"
#include "burrow/segment/label_statistics.h"
#include "burrow/segment/porosity.h"

namespace burrow::segment {

void flag_container_contact(GrainTable& grains, const Volume& labels, const Container& c,
                            double clearance) {
  if (!c.defined() || grains.size() == 0)
    return;
  std::unordered_map<std::uint32_t, std::size_t> row_of;
  for (std::size_t r = 0; r < grains.size(); ++r)
    row_of.emplace(grains.id[r], r);
  const std::int64_t nx = labels.dims[0], ny = labels.dims[1], nz = labels.dims[2];
  const std::span<const std::uint32_t> v = labels.as<std::uint32_t>();
  std::size_t at = 0;
  for (std::int64_t k = 0; k < nz; ++k) {
    const double z = labels.origin[2] + double(k) * labels.spacing[2] - c.axis_center[2];
    const double wall = c.bottom_radius + (c.top_radius - c.bottom_radius) * z / c.height;
    for (std::int64_t j = 0; j < ny; ++j) {
      const double y = labels.origin[1] + double(j) * labels.spacing[1] - c.axis_center[1];
      for (std::int64_t i = 0; i < nx; ++i, ++at) {
        const std::uint32_t label = v[at];
        if (label == 0)
          continue;
        const double x = labels.origin[0] + double(i) * labels.spacing[0] - c.axis_center[0];
        if (wall - std::hypot(x, y) < clearance || z < clearance) {
          if (auto it = row_of.find(label); it != row_of.end())
            grains.flags[it->second] |= grain_touches_container;
        }
      }
    }
  }
}

GrainStageResult run_grain_stage(const Volume& scan, const Parameters& parameters,
                                 const Container& container, GrainStageOptions options,
                                 Progress progress) {
  GrainStageResult out;
  const double avatar_share = options.build_avatars ? 0.3 : 0.0;
  const double segmented = 0.95 - avatar_share;
  const auto& sp = parameters.segmentation;
  if (options.detect_container && container.defined()) {
    throw ParameterError("'" + scan.source_path +
                         "': a container given and one to find in the scan; expected one");
  }
  // The segmentation and the container's detection see the denoised scan; the porosity
  // below keeps the raw grey values, whose window means the filter would only blur.
  NonLocalMeansResult filtered;
  const Volume* grey = &scan;
  double begin = 0;
  if (sp.denoise_patch_radius_voxels > 0) {
    NonLocalMeansOptions denoise;
    denoise.patch_radius = sp.denoise_patch_radius_voxels;
    denoise.search_radius = sp.denoise_search_radius_voxels;
    denoise.strength = sp.denoise_strength;
    // The filter reads the whole scan: a streamed one is loaded for it, and let go after.
    const Volume loaded =
        scan.in_memory() ? Volume{} : io::load_voxels(scan, progress.sub_range(0.0, 0.02));
    filtered =
        non_local_means(scan.in_memory() ? scan : loaded, denoise, progress.sub_range(0.02, 0.3));
    out.denoise_noise_sigma = filtered.noise_sigma;
    out.denoise_h = filtered.h;
    grey = &filtered.denoised;
    begin = 0.3;
  }
  out.container = container;
  if (options.detect_container) {
    try {
      out.detection =
          detect_container(*grey, scan.source_path, progress.sub_range(begin, begin + 0.02));
      out.container = out.detection.container;
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& e) {
      if (!options.container_optional)
        throw;
      out.detection = {};
      out.container_note = e.what();
    }
    begin += 0.02;
  }
  out.segmentation =
      segment_scan(*grey, parameters, out.container, progress.sub_range(begin, segmented));
  filtered = {};
  {
    LabelRepairOptions repair;
    repair.merge_face_fraction = parameters.segmentation.repair_merge_face_fraction;
    repair.split_excess = parameters.segmentation.repair_split_excess;
    repair.split_h_voxels = parameters.segmentation.repair_split_h_voxels;
    repair.min_grain_voxels = parameters.segmentation.min_grain_voxels;
    repair.repair = options.repair_labels;
    out.repair = repair_labels(out.segmentation.labels, repair,
                               progress.sub_range(segmented, segmented + 0.005));
    if (options.repair_labels && (!out.repair.merged.empty() || !out.repair.split.empty()))
      out.segmentation.grains = measure_labels(out.segmentation.labels, parameters.dem.density);
  }
  GrainTable& grains = out.segmentation.grains;
  const Volume& labels = out.segmentation.labels;
  // The mask leaves one voxel of wall; a grain within 1.5 voxels of it touches the wall.
  flag_container_contact(grains, labels, out.container, 2.5 * labels.spacing[0]);
  for (std::size_t r = 0; r < grains.size(); ++r) {
    if (grains.flags[r] & (grain_cut_by_top | grain_cut_by_bottom))
      grains.flags[r] |= grain_non_physical;
  }
  out.porosity = measure_porosity(scan, out.segmentation.peaks, out.container,
                                  parameters.segmentation.porosity_window_mm * 1e-3,
                                  progress.sub_range(segmented + 0.005, segmented + 0.01));
  out.contacts =
      find_label_contacts(labels, 1, progress.sub_range(segmented + 0.01, segmented + 0.05));
  count_coordination(grains, out.contacts);
  if (options.build_avatars) {
    avatar::AvatarBuild build = avatar::build_avatars(labels, grains, parameters,
                                                      progress.sub_range(segmented + 0.05, 0.97));
    avatar::apply_avatar_measurements(grains, build, parameters.dem.density);
    out.avatars_failed = build.failed.size();
    out.avatars = std::move(build.avatars);
    progress.begin_step("contracting overlapping grains");
    out.contraction = avatar::contract_overlapping(out.avatars, out.contacts,
                                                   parameters.avatar.max_initial_overlap_fraction);
    std::unordered_map<std::uint32_t, std::size_t> row_of;
    for (std::size_t r = 0; r < grains.size(); ++r)
      row_of.emplace(grains.id[r], r);
    for (const std::uint32_t id : out.contraction.contracted)
      grains.flags[row_of.at(id)] |= grain_contracted;
  }
  progress.update(1.0);
  return out;
}

Project make_segmented_project(GrainStageResult&& stage, const Volume& scan,
                               const std::filesystem::path& scan_path, const Parameters& parameters,
                               const Container& container) {
  Project project;
  project.name = scan_path.stem().string();
  project.parameters = parameters;
  project.container = container;
  project.porosity = std::move(stage.porosity);
  Scan reference;
  reference.name = scan_path.filename().string();
  reference.role = ScanRole::reference;
  reference.volume.dims = scan.dims;
  reference.volume.spacing = scan.spacing;
  reference.volume.origin = scan.origin;
  reference.volume.type = scan.type;
  // Absolute, so the project finds its scan from wherever it is opened.
  reference.volume.source_path = scan.source_path.empty()
                                     ? std::string{}
                                     : std::filesystem::absolute(scan.source_path).string();
  reference.volume.source_checksum = scan.source_checksum;
  project.scans.push_back(std::move(reference));
  project.grains = std::move(stage.segmentation.grains);
  project.contacts = std::move(stage.contacts);
  project.avatars = std::move(stage.avatars);
  project.excavation.removal_frame.assign(project.grains.size(), Excavation::never_removed);
  project.excavation.moved.assign(project.grains.size(), 0);
  project.set_provenance(
      make_provenance("segment", parameters, {std::filesystem::absolute(scan_path).string()}));
  return project;
}

}  // namespace burrow::segment
