#pragma once
// Grains that moved rather than vanished: a grain whose core went dark in a frame is
// looked for nearby, by the correlation of its own shape with the frame.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "burrow/model/avatar.h"
#include "burrow/model/grain_table.h"
#include "burrow/track/frame_image.h"
#include "burrow/track/reference_model.h"
#include "burrow/track/removal_detection.h"

namespace burrow::track {

struct MovedSearch {
  double max_shift_radii = 1.5;  ///< search this far (× the grain's equivalent radius)
  double min_shift_radii = 0.5;  ///< a shorter shift is not a move (the core went dark)
  double min_correlation = 0.8;  ///< of the grain's shape with the frame where it is found
  double max_occupied = 0.2;     ///< fraction of its core that may land in grains still there
};

/// Tests grains whose core went dark in a frame. For each candidate row, its template —
/// the lattice points within two voxels outside its surface and inside it, valued by the
/// grain's own solid fraction — is shifted over a grid (two voxels, then one around the
/// best) within max_shift, and correlated with the frame's grey values (Pearson). The
/// grain moved when the best shift is at least min_shift, correlates at least
/// min_correlation, puts its core above `threshold` (normalised grey) and lands at most
/// max_occupied of its core inside grains still present (`present`, per row; their
/// equivalent spheres). Returns one flag per candidate. Parallel over candidates,
/// deterministic.
[[nodiscard]] std::vector<std::uint8_t> moved_grains(
    const GrainTable& grains, const AvatarSet& avatars, const ReferenceModel& model,
    const FrameSampler& frame, const GreyLevels& levels, const NormalisationParameters& targets,
    double threshold, std::span<const std::size_t> candidates,
    std::span<const std::uint8_t> present, const MovedSearch& search = {});

}  // namespace burrow::track
