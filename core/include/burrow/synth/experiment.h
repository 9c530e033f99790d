#pragma once
// Synthetic time-lapse XRCT experiments with exact ground truth: a sand sample in the
// paper's frustum container, its high-resolution scan, an ant excavation over time and
// the low-resolution scans of each frame (`burrow-cli synth`).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "burrow/model/project.h"
#include "burrow/progress.h"
#include "burrow/synth/granular_sample.h"

namespace burrow::synth {

struct ExperimentOptions {
  std::string preset = "demo";
  std::uint64_t seed = 1;
  std::int64_t grains = 3000;       ///< grains in the packing
  int frames = 12;                  ///< low-resolution frames 1..frames
  std::vector<int> missing_frames;  ///< frames not scanned (gaps in the series)
  int tunnels_min = 1, tunnels_max = 3;
  double grain_diameter_mm = 2.3;   ///< mean equivalent diameter
  double grain_size_spread = 0.06;  ///< relative standard deviation (sieved sand)
  double packing_fraction = 0.60;   ///< of the spheres, before shaping
  double hr_voxel_mm = 0.07;
  double lr_voxel_mm = 0.14;
  double frame_interval_minutes = 10;
  double blur_sigma_voxels = 0.7;  ///< Gaussian point-spread function
  double noise_fraction = 0.10;    ///< noise σ / (solid − pore grey)
  /// Each frame is rotated about the sample's centre by up to this angle (uniform, random
  /// axis) and shifted by up to this many frame voxels along each axis.
  double frame_misalignment_deg = 0.5;
  double frame_misalignment_voxels = 1;
  GrainShapeOptions shapes;
};

/// `tiny` (≈ 300 grains, 4 frames), `demo` (≈ 3,000 grains, 12 frames), `paper` (≈ 60,000
/// grains, 52 frames with an overnight gap). Throws ParameterError for other names.
[[nodiscard]] ExperimentOptions experiment_preset(std::string_view name);

/// One tunnel of the truth: a polyline from the sand surface down.
struct TunnelTruth {
  std::vector<Vec3> vertices;                  ///< m, from the mouth
  double radius = 0;                           ///< m: grains with centres this close are dug out
  int start_frame = 1;                         ///< first frame in which it has advanced
  std::vector<double> segment_digging_angles;  ///< rad, per segment
  [[nodiscard]] double length() const;
};

/// What the generator measured about what it made.
struct ExperimentSummary {
  std::size_t grains = 0;
  double sphere_packing_fraction = 0;
  double solid_fraction = 0;             ///< labelled voxels / container voxels below the surface
  double mean_coordination = 0;          ///< face-adjacent distinct neighbours per grain
  std::uint64_t overlapping_voxels = 0;  ///< voxels claimed by two grains (must be 0)
  std::size_t removed_grains = 0;
  std::size_t tunnels = 0;
  Index3 hr_dims{}, lr_dims{};
  std::vector<int> frame_indices;  ///< frames written
  double seconds = 0;
};

/// Writes DIR/scan-hr.tif, DIR/frames/frame-NNN.tif and DIR/truth.h5 (docs/file-format.md),
/// streaming slab by slab so that memory stays bounded by a slab plus the grain model.
/// Deterministic for the options (seed included). Nothing is left half-written: each file
/// appears complete or not at all.
ExperimentSummary write_experiment(const ExperimentOptions& options,
                                   const std::filesystem::path& dir, Progress progress = {});

/// Truth of a written experiment, as read back from truth.h5.
struct ExperimentTruth {
  Container container;
  double fill_height = 0;
  GrainTable grains;                        ///< measured from the truth labels
  std::vector<std::int32_t> removal_frame;  ///< per grain row; −1 never
  std::vector<std::int32_t> frame_indices;
  std::vector<RigidTransform> frame_to_reference;
  std::vector<TunnelTruth> tunnels;
  std::vector<Vec3> semi_axes;        ///< per grain row, m
  double hr_voxel = 0, lr_voxel = 0;  ///< m
  std::string generator_json;
};

[[nodiscard]] ExperimentTruth read_truth(const std::filesystem::path& truth_file);

}  // namespace burrow::synth
