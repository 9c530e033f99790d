#pragma once
// Stage 2: which grains the ants removed, frame by frame (`burrow-cli track`).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "burrow/model/project.h"
#include "burrow/progress.h"
#include "burrow/track/registration.h"
#include "burrow/track/removal_detection.h"

namespace burrow::track {

struct FrameFile {
  std::int32_t index = 0;  ///< the last number in the file name
  std::filesystem::path path;
};

/// The frames of a time series and the gaps in it.
struct FrameSeries {
  std::vector<FrameFile> frames;      ///< by index
  std::vector<std::int32_t> missing;  ///< indices between 1 and the last frame with no file
};

/// The volume files in a folder, or those matching a pattern whose file-name part may
/// hold `*` and `?` ("scans/frame-*.tif"). Each file's frame index is the last number
/// in its name. Throws FileError naming the folder or pattern when nothing matches, and
/// naming both files when two have the same index.
[[nodiscard]] FrameSeries find_frames(const std::filesystem::path& folder_or_pattern);

struct TrackOptions {
  std::optional<double> voxel_size_mm;  ///< overrides the frames' metadata
  RegistrationOptions registration;
};

/// What tracking measured in one frame.
struct TrackedFrame {
  std::int32_t index = 0;
  std::filesystem::path path;
  Volume geometry;                    ///< dims, spacing, origin, type; no voxels
  RigidTransform frame_to_reference;  ///< from registration
  double correlation = 0;             ///< of the registration, 0..1
  /// Registered a second time from no misalignment, because starting from the previous
  /// frame's alignment ended below a correlation of 0.5; the better of the two is kept.
  bool registration_retried = false;
  double residual_voxels = 0;  ///< RMS local misalignment left after registration
  /// The same over 64 grains before the refinement by local shifts
  /// (RegistrationOptions::refinement_rounds).
  double residual_before_refinement_voxels = 0;
  GreyLevels levels;                  ///< raw pore and solid grey before normalisation
  std::size_t grains_not_imaged = 0;  ///< grains with most of their core outside the frame
  std::size_t newly_removed = 0;      ///< grains whose removal frame is this one
  double seconds = 0;
};

struct TrackResult {
  std::vector<TrackedFrame> frames;
  std::vector<std::int32_t> missing_frames;
  Excavation excavation;              ///< removal frame per grain row of the project
  std::size_t grains_as_spheres = 0;  ///< grains without an avatar, modelled as spheres
  std::size_t grains_with_thin_core = 0;
  std::size_t removed = 0;
  /// Removed grains flagged as moved (Excavation::moved): found again nearby in the frame
  /// where their core first went dark (track::moved_grains).
  std::size_t moved = 0;
  double seconds = 0;
};

/// Registers every frame to the project's grains, normalises it, measures each grain's
/// core and decides the removal frames (RemovalParameters). Frames are read one at a
/// time, so memory stays at one frame plus the reference model. Throws ParameterError
/// for a project without grains, FileError naming a frame that cannot be read or
/// registered, Cancelled when cancelled (the project is not touched either way).
[[nodiscard]] TrackResult run_track_stage(const Project& project, const FrameSeries& series,
                                          const Parameters& parameters,
                                          const TrackOptions& options = {}, Progress progress = {});

/// Stores a tracking result in the project: the frames as scans (geometry, registration,
/// residual), the excavation and the provenance. Replaces earlier frames and tunnels
/// (they derive from the old removals).
void apply_track_result(Project& project, TrackResult&& result, const Parameters& parameters);

}  // namespace burrow::track
