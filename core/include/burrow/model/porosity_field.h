#pragma once
// The sand's grey-level porosity in windows of the reference scan, and in bulk.

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "burrow/model/types.h"

namespace burrow {

struct PorosityField {
  double window = 0;            ///< m: the window edge asked for; 0: not measured
  Vec3 step{0, 0, 0};           ///< m: the windows' real edges (whole voxels), centre spacing
  Index3 dims{0, 0, 0};         ///< windows along x, y, z
  Vec3 origin{0, 0, 0};         ///< m: centre of window (0, 0, 0), reference-scan world frame
  std::vector<float> porosity;  ///< per window (x fastest), 0..1; NaN: less than half sand
  double bulk = std::numeric_limits<double>::quiet_NaN();  ///< over every sand voxel
  double sand_top_z = 0;  ///< m: the sand's surface as measured (voxels above are not sand)

  [[nodiscard]] bool measured() const { return window > 0; }
  friend bool operator==(const PorosityField& a, const PorosityField& b) {
    // NaN marks "no value" here, and two fields with the same gaps are the same field.
    const auto same = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
    if (a.window != b.window || a.step != b.step || a.dims != b.dims || a.origin != b.origin ||
        !same(a.bulk, b.bulk) || a.sand_top_z != b.sand_top_z ||
        a.porosity.size() != b.porosity.size())
      return false;
    for (std::size_t i = 0; i < a.porosity.size(); ++i)
      if (!same(a.porosity[i], b.porosity[i]))
        return false;
    return true;
  }
};

}  // namespace burrow
