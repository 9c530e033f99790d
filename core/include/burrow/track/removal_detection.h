#pragma once
// Per-frame measurements of every grain's core in a registered frame, grey-value
// normalisation, and the rule that turns them into removal frames (docs/algorithms.md
// "Removal detection").

#include <cstdint>
#include <span>
#include <vector>

#include "burrow/model/grain_table.h"
#include "burrow/params/parameters.h"
#include "burrow/track/frame_image.h"
#include "burrow/track/local_shifts.h"
#include "burrow/track/reference_model.h"

namespace burrow::track {

/// Mean grey value of each grain's core points in the frame (raw grey units), NaN for a
/// grain with fewer than half of its core points inside the frame. Parallel over grains.
[[nodiscard]] std::vector<float> core_means(const ReferenceModel& model, const FrameSampler& frame);

/// The frame's pore and solid grey levels (raw units).
struct GreyLevels {
  double pore = 0;  ///< median over the reference's pore points
  double solid =
      0;  ///< median core mean of the grains brighter than halfway to the 90th percentile
};

/// Measures the levels that normalisation maps to the pore and solid targets. The pore
/// level is measured where the reference has pores; the solid level from the grains that
/// are still there, so that it holds whatever fraction of grains has gone (down to 10 %
/// remaining). Throws FileError naming `frame_name` when the two levels are not distinct
/// (a frame of something else, or blank).
[[nodiscard]] GreyLevels measure_grey_levels(const ReferenceModel& model, const FrameSampler& frame,
                                             std::span<const float> core_mean,
                                             const std::string& frame_name);

/// Maps a raw grey value linearly so that `levels` land on the targets (spam's 64/191).
[[nodiscard]] inline double normalise_grey(double grey, const GreyLevels& levels,
                                           const NormalisationParameters& targets) {
  return targets.pore_grey + (grey - levels.pore) * (targets.solid_grey - targets.pore_grey) /
                                 (levels.solid - levels.pore);
}

/// Removal frames from per-frame normalised core means (`normalised[f][r]`, frames in time
/// order with indices `frame_indices`): a grain is removed at the first frame where its
/// mean is below `threshold` (with `confirm_next_frame`, only when the next frame agrees or
/// there is none), and stays removed. NaN (not imaged) never removes a grain.
[[nodiscard]] std::vector<std::int32_t> removal_frames(
    std::span<const std::int32_t> frame_indices, const std::vector<std::vector<float>>& normalised,
    const RemovalParameters& parameters);

}  // namespace burrow::track
