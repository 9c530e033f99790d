#pragma once
// Rigid registration of a low-resolution frame to the reference model (ITK v4:
// versor rigid transform, normalised correlation, regular-step gradient descent, on a
// pyramid of block averages).

#include <string>
#include <vector>

#include "burrow/model/types.h"
#include "burrow/progress.h"
#include "burrow/track/frame_image.h"
#include "burrow/track/reference_model.h"

namespace burrow::track {

struct RegistrationOptions {
  /// Pyramid levels, each half the resolution of the next. The coarsest (blocks of 8 at
  /// the defaults, about a grain) sees the sample's shape rather than its grains, which
  /// keeps the optimiser out of the local optima one grain spacing apart; the finest, at
  /// full resolution, takes the error to a small fraction of a voxel.
  int levels = 4;
  int finest_block = 1;  ///< the finest level averages blocks of this many voxels a side
  std::size_t points_per_level = 20'000;  ///< fixed sample points per level
  int iterations_per_level = 40;
  /// Rounds of refinement after the pyramid (track::fit_to_local_shifts): the rigid fit to
  /// where the frame shows a sample of grains, kept while it lowers their residual.
  int refinement_rounds = 2;
};

struct RegistrationResult {
  RigidTransform frame_to_reference;  ///< x_reference = R x_frame + t
  double correlation = 0;             ///< normalised correlation at the finest level, 0..1
  int iterations = 0;                 ///< over all levels
};

/// The reference model's solid fraction as an image pyramid with its sample points,
/// built once and shared by the registration of every frame.
struct ReferencePyramid {
  struct Level {
    Lattice lattice;
    std::vector<float> solid;                          ///< per lattice point
    std::vector<std::array<double, 3>> sample_points;  ///< world m, inside the sample
  };
  std::vector<Level> levels;  ///< coarsest first
};

[[nodiscard]] ReferencePyramid make_reference_pyramid(const ReferenceModel& model,
                                                      const RegistrationOptions& options);

/// A frame's pyramid: scratch that register_frame fills and that is reused from frame to
/// frame, so that a series allocates it once.
struct FramePyramid {
  std::vector<std::vector<float>> levels;  ///< coarsest first, like ReferencePyramid
};

/// Finds the rigid transform that best aligns `frame` with the reference, starting from
/// `initial`. The correlation metric makes it insensitive to the frame's brightness and
/// contrast. Deterministic for a given thread count. Throws FileError naming
/// `frame_name` when ITK fails (for instance when the frame does not overlap the sample).
[[nodiscard]] RegistrationResult register_frame(const ReferencePyramid& reference,
                                                const FrameImage& frame,
                                                const RigidTransform& initial,
                                                const RegistrationOptions& options,
                                                const std::string& frame_name,
                                                FramePyramid& scratch, Progress progress = {});

}  // namespace burrow::track
