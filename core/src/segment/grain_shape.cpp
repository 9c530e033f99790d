#include "burrow/segment/grain_shape.h"

#include <algorithm>
#include <cmath>

namespace burrow::segment {

Vec3 equivalent_ellipsoid_axes(const Vec3& inertia, double mass) {
  std::array<double, 3> I{inertia[0], inertia[1], inertia[2]};
  std::sort(I.begin(), I.end());
  const auto axis = [&](double a, double b, double c) {
    return std::sqrt(std::max(0.0, 2.5 * (b + c - a) / mass));
  };
  // The smallest moment is about the longest axis.
  return {axis(I[0], I[1], I[2]), axis(I[1], I[0], I[2]), axis(I[2], I[0], I[1])};
}

ShapeDescriptors shape_descriptors(const Vec3& inertia, double mass) {
  ShapeDescriptors d;
  d.axes = equivalent_ellipsoid_axes(inertia, mass);
  d.elongation = d.axes[0] > 0 ? d.axes[1] / d.axes[0] : 1;
  d.flatness = d.axes[1] > 0 ? d.axes[2] / d.axes[1] : 1;
  return d;
}

}  // namespace burrow::segment
