#pragma once
// One scan of the time series: a volume, its place in time and its alignment.

#include <string>

#include "burrow/model/types.h"
#include "burrow/model/volume.h"

namespace burrow {

enum class ScanRole : std::uint8_t {
  reference,  ///< the high-resolution scan before the ants (frame 0)
  frame,      ///< a low-resolution scan of the time series
};

struct Scan {
  std::string name;  ///< user-facing label, e.g. "frame-012"
  ScanRole role{ScanRole::frame};
  int frame_index{0};      ///< 0 for the reference scan, 1.. for frames
  double time_minutes{0};  ///< minutes since the reference scan
  Volume volume;           ///< geometry always; voxels only for small scans
  /// Maps this scan's world coordinates onto the reference scan's (identity until the
  /// tracking stage has registered the scan).
  RigidTransform to_reference;
  double registration_residual_voxels{0};  ///< residual misalignment after registration

  friend bool operator==(const Scan&, const Scan&) = default;
};

}  // namespace burrow
