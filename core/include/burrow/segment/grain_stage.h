#pragma once
// The whole of stage 1: scan → labels, grain table, contacts and avatars
// (notes/science.md §1). The CLI's `segment`, the app and scripts run this.

#include <cstddef>
#include <filesystem>
#include <string>

#include "burrow/avatar/contraction.h"
#include "burrow/model/avatar.h"
#include "burrow/model/contact_list.h"
#include "burrow/model/project.h"
#include "burrow/segment/container_detection.h"
#include "burrow/segment/label_repair.h"
#include "burrow/segment/segmentation.h"

namespace burrow::segment {

struct GrainStageOptions {
  bool build_avatars = true;
  /// Join grains cut in two and re-split labels holding two grains (repair_labels);
  /// false: only diagnose them (the report lists them, the labels stay).
  bool repair_labels = true;
  /// Find the container in the scan (segment::detect_container, after the denoising)
  /// instead of taking one; the container argument must then be undefined.
  bool detect_container = false;
  /// With detect_container: a scan in which no container is found (grains without a wall
  /// around them) is segmented without one, and `container_note` says why, instead of
  /// failing.
  bool container_optional = false;
};

struct GrainStageResult {
  SegmentationResult segmentation;  ///< labels and the grain table with every measurement
  ContactList contacts;
  AvatarSet avatars;
  std::size_t avatars_failed = 0;  ///< grains flagged non-physical for want of an avatar
  avatar::ContractionResult contraction;
  PorosityField porosity;        ///< grey-level porosity of the sand (segment::measure_porosity)
  LabelRepairReport repair;      ///< cut and merged grains found (and mended unless told not to)
  Container container;           ///< the container the stage used: given, or found in the scan
  ContainerDetection detection;  ///< with detect_container: the fit (slices 0 otherwise)
  /// With container_optional, why no container was found (empty when one was).
  std::string container_note;
  double denoise_noise_sigma = 0;  ///< σ of the noise non-local means removed; 0: not denoised
  double denoise_h = 0;            ///< the filter's h (grey values)
};

/// Non-local means (when `segmentation.denoise_patch_radius_voxels` > 0), the container's
/// detection (with `options.detect_container`; a noisy scan's histogram may show no valley
/// before it is denoised), segment_scan, then:
/// the repair of cut and merged grains (repair_labels), the porosity field
/// (windows of `segmentation.porosity_window_mm`), flags (grains touching the container's wall or
/// bottom, when a container is given; grains cut by the top or bottom of the scan are also flagged
/// non-physical, kept out of simulation), contacts and coordination numbers from the
/// labels, avatars with their surface area and sphericity, and uniform contraction of
/// grains that overlap a neighbour by more than `avatar.max_initial_overlap_fraction` of
/// the smaller bounding radius (flagged contracted). Progress covers every step;
/// cancelling throws Cancelled and leaves nothing behind.
/// The scan may be streamed (io::open_scan: no voxels in memory, read from
/// `scan.source_path` a few slices at a time by every pass), which the CLI does so that the
/// scan is never held beside the labels; the results are the same either way. Non-local
/// means loads a streamed scan for the filter's duration.
[[nodiscard]] GrainStageResult run_grain_stage(const Volume& scan, const Parameters& parameters,
                                               const Container& container = {},
                                               GrainStageOptions options = {},
                                               Progress progress = {});

/// A new project of the stage's results: the reference scan's geometry and file (its
/// voxels stay in the file), grains, contacts, avatars, an excavation with nothing removed,
/// the parameters, the container and the "segment" provenance naming the scan.
[[nodiscard]] Project make_segmented_project(GrainStageResult&& stage, const Volume& scan,
                                             const std::filesystem::path& scan_path,
                                             const Parameters& parameters,
                                             const Container& container);

/// Sets grain_touches_container on every grain with a voxel centre closer than
/// `clearance` (m) to the container's side or bottom (the masked wall included).
void flag_container_contact(GrainTable& grains, const Volume& labels, const Container& container,
                            double clearance);

}  // namespace burrow::segment
