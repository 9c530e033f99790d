#pragma once
// Block matching after registration: how far the frame shows each of a sample of grains
// from where the registration puts it, the residual misalignment that gives, and the
// rigid transform those matches call for (docs/algorithms.md "Removal detection").

#include <cstdint>
#include <span>
#include <vector>

#include "burrow/model/grain_table.h"
#include "burrow/model/types.h"
#include "burrow/track/frame_image.h"
#include "burrow/track/reference_model.h"

namespace burrow::track {

/// One grain matched in the frame.
struct GrainShift {
  std::size_t row = 0;  ///< the grain's row in the grain table
  /// Frame voxels from where the registration maps the grain's surroundings to where the
  /// frame shows them.
  Vec3 shift_voxels{};
};

/// For up to `max_grains` grains with `present` set, spread over the sample (every n-th
/// row): the translation (frame voxels) that best aligns the frame around the grain with
/// the reference model there — Gauss–Newton on translation, gain and offset over the
/// lattice points within its radius plus 1.5 voxels. Grains whose match does not converge
/// within 3 voxels, or that lie mostly outside the frame, are left out. Parallel over
/// grains; the result does not depend on the thread count.
[[nodiscard]] std::vector<GrainShift> local_shifts(const ReferenceModel& model,
                                                   const FrameSampler& frame,
                                                   const GrainTable& grains,
                                                   std::span<const std::uint8_t> present,
                                                   std::size_t max_grains = 256);

/// The root mean square length (frame voxels) of the shifts; NaN for none.
[[nodiscard]] double rms_shift_voxels(std::span<const GrainShift> shifts);

/// Residual misalignment after registration: rms_shift_voxels of the local shifts.
[[nodiscard]] double residual_misalignment_voxels(const ReferenceModel& model,
                                                  const FrameSampler& frame,
                                                  const GrainTable& grains,
                                                  std::span<const std::uint8_t> present,
                                                  std::size_t max_grains = 256);

/// The rigid transform (x_reference = R x_frame + t) that maps where the frame shows the
/// matched grains onto their centroids, least squares (Kabsch), fitted again without the
/// matches more than three times the median residual (and at least half a voxel) off.
/// `frame_to_reference` is the registration the shifts were measured under. Returns it
/// unchanged when fewer than six grains were matched.
[[nodiscard]] RigidTransform fit_to_local_shifts(const FrameImage& image,
                                                 const RigidTransform& frame_to_reference,
                                                 const GrainTable& grains,
                                                 std::span<const GrainShift> shifts);

}  // namespace burrow::track
