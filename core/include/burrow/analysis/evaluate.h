#pragma once
// Comparison of what the pipeline found with the truth of a synthetic experiment
// (`burrow-cli evaluate`). Each stage's metrics are computed only when the stage has run.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "burrow/model/project.h"
#include "burrow/progress.h"
#include "burrow/synth/experiment.h"

namespace burrow::analysis {

/// Grain-level agreement of two label volumes on the same grid.
///
/// A predicted and a truth grain match when their intersection over union (IoU) is at
/// least 0.5, which makes matches one-to-one. A truth grain is *split* when two or more
/// predicted labels each cover at least 10 % of it; it is *merged* when a predicted label
/// covering at least 10 % of it also covers at least 10 % of another truth grain.
struct SegmentationMetrics {
  std::size_t truth_grains = 0, predicted_grains = 0, matched = 0;
  double precision = 0, recall = 0, f1 = 0;
  double median_iou = 0;                           ///< over truth grains, each with its best IoU
  double split_fraction = 0, merged_fraction = 0;  ///< of truth grains
  double median_centroid_error_voxels = 0;         ///< over matched pairs
  double median_volume_error = 0;                  ///< |Vp − Vt| / Vt over matched pairs
};

/// Streams both volumes slice by slice (any format of io/volume_io.h; the truth's labels
/// are the dataset "labels" of truth.h5). Throws FileError when their dimensions differ or
/// either is not a uint32 label volume.
[[nodiscard]] SegmentationMetrics evaluate_segmentation(
    const std::filesystem::path& predicted_labels, const std::filesystem::path& truth_labels,
    Progress progress = {});

/// Removal frames of the project's grains against the truth. Project grains are matched
/// to truth grains by nearest centroid within half the truth grain's radius.
struct RemovalMetrics {
  std::size_t matched_grains = 0;
  std::size_t truth_removed = 0;      ///< matched grains removed in the truth
  double exact_fraction = 0;          ///< of truth_removed: same frame
  double off_by_one_fraction = 0;     ///< of truth_removed: one frame early or late
  double missed_fraction = 0;         ///< of truth_removed: never removed in the project
  std::size_t false_removals = 0;     ///< kept in the truth, removed in the project
  double false_removal_fraction = 0;  ///< of matched kept grains
};

[[nodiscard]] RemovalMetrics evaluate_removal(const GrainTable& grains,
                                              const Excavation& excavation,
                                              const synth::ExperimentTruth& truth);

/// The frames' registrations against the truth's: per frame matched by index, the RMS
/// over the truth grains' centroids of the distance between where the two transforms put
/// them, in low-resolution voxels.
struct RegistrationMetrics {
  std::size_t frames = 0;  ///< frames present in both
  double mean_error_voxels = 0, max_error_voxels = 0;
  std::vector<double> error_voxels;  ///< per matched frame, in frame order
};

[[nodiscard]] RegistrationMetrics evaluate_registration(const std::vector<Scan>& scans,
                                                        const synth::ExperimentTruth& truth);

/// Grains and avatars of a project against the truth's grains (matched by nearest
/// centroid within half the truth radius). Volumes are compared with the truth labels'
/// voxel volumes, centres with their centroids, bounding radii with the truth's
/// max-distance radius; coordination numbers are averaged over matched grains.
struct GrainMetrics {
  std::size_t matched_grains = 0;
  double mean_coordination = 0, truth_mean_coordination = 0;
  std::size_t avatars = 0, matched_avatars = 0;
  double median_avatar_volume_error = 0;         ///< |V − V_truth| / V_truth
  double median_avatar_centre_error_voxels = 0;  ///< high-resolution voxels
  double median_bounding_radius_error = 0;       ///< |R − R_truth| / R_truth
};

[[nodiscard]] GrainMetrics evaluate_grains(const Project& project,
                                           const synth::ExperimentTruth& truth);

/// Tunnels of the project against the truth's centrelines. A truth tunnel is found when a
/// project tunnel's sample points lie within one grain diameter of its centreline in the
/// RMS sense; project tunnels matching no truth tunnel are invented.
struct TunnelMetrics {
  std::size_t truth_tunnels = 0, project_tunnels = 0, found = 0, invented = 0;
  double centreline_rms_mm = 0;        ///< mean over found tunnels
  double digging_angle_error_deg = 0;  ///< mean |angle − truth segment angle| over samples
  /// Mean over found tunnels of |r − r_truth| / r_truth, r the mean hull radius over the
  /// samples whose section has a hull (three or more points not in a line).
  double radius_error = 0;
  double moment_radius_error = 0;  ///< the same for the second-moment radius
  double wall_radius_error = 0;    ///< the same for the wall radius
  /// Mean over found tunnels of |r − r_truth| / r_truth for the tunnels' tube radii
  /// (tunnel::tube_radii; 0 when none were given).
  double tube_radius_error = 0;
  double degenerate_sections = 0;  ///< fraction of samples without a hull
};

/// `tube_radii`: one per project tunnel (tunnel::tube_radii), or empty.
[[nodiscard]] TunnelMetrics evaluate_tunnels(const std::vector<Tunnel>& tunnels,
                                             const synth::ExperimentTruth& truth,
                                             double grain_diameter,
                                             const std::vector<double>& tube_radii = {});

}  // namespace burrow::analysis
