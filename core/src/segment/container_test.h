#pragma once
// Which voxel centres of a scan lie inside a container shrunk by a margin, without a mask of
// the scan (segmentation and porosity test voxel by voxel as they pass over the slices).

#include <cstdint>
#include <vector>

#include "burrow/model/project.h"
#include "burrow/model/volume.h"

namespace burrow::segment {

// Per slice, per row and per column squared offsets from the axis, so the test is two
// additions per voxel. An undefined container holds every voxel.
class ContainerTest {
 public:
  ContainerTest(const Volume& scan, const Container& c, double margin) : defined_(c.defined()) {
    if (!defined_)
      return;
    const std::int64_t nx = scan.dims[0], ny = scan.dims[1], nz = scan.dims[2];
    xx_.resize(static_cast<std::size_t>(nx));
    yy_.resize(static_cast<std::size_t>(ny));
    rr_.resize(static_cast<std::size_t>(nz));
    for (std::int64_t i = 0; i < nx; ++i) {
      const double x = scan.origin[0] + double(i) * scan.spacing[0] - c.axis_center[0];
      xx_[static_cast<std::size_t>(i)] = x * x;
    }
    for (std::int64_t j = 0; j < ny; ++j) {
      const double y = scan.origin[1] + double(j) * scan.spacing[1] - c.axis_center[1];
      yy_[static_cast<std::size_t>(j)] = y * y;
    }
    for (std::int64_t k = 0; k < nz; ++k) {
      const double z = scan.origin[2] + double(k) * scan.spacing[2] - c.axis_center[2];
      const double R = c.bottom_radius + (c.top_radius - c.bottom_radius) * z / c.height - margin;
      // A negative squared radius: no voxel of the slice is inside.
      rr_[static_cast<std::size_t>(k)] = z < margin || z > c.height - margin || R <= 0 ? -1 : R * R;
    }
  }
  [[nodiscard]] bool inside(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return !defined_ || xx_[static_cast<std::size_t>(i)] + yy_[static_cast<std::size_t>(j)] <
                            rr_[static_cast<std::size_t>(k)];
  }

 private:
  bool defined_;
  std::vector<double> xx_, yy_, rr_;
};

}  // namespace burrow::segment
