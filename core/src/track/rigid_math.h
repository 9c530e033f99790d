#pragma once
// Private to core/src/track: a rigid transform as the inverse map's matrix and offset.
// Kept out of registration.cpp on purpose: ITK 5.2 carries its own copy of Eigen
// (ITK-5.2/itkeigen), and including the system Eigen beside it in one translation unit
// mixes the two (UBSan caught a null load in Eigen code from both copies).

#include "burrow/model/types.h"

namespace burrow::track {

/// x = M y + o, row-major M.
struct Affine {
  double m[3][3];
  double o[3];
};

/// The map reference → frame, the inverse of frame_to_reference (x_ref = R x_frame + t).
[[nodiscard]] Affine reference_to_frame(const RigidTransform& frame_to_reference);

/// frame_to_reference from the map reference → frame (M a rotation).
[[nodiscard]] RigidTransform frame_to_reference_of(const Affine& reference_to_frame);

}  // namespace burrow::track
