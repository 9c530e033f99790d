#pragma once
// Shape descriptors derived from a grain's mass properties.

#include <array>

#include "burrow/model/types.h"

namespace burrow::segment {

/// Semi-axes (m, a ≥ b ≥ c) of the solid ellipsoid with the same mass and principal
/// moments of inertia: for an ellipsoid I₁ = m(b² + c²)/5 and cyclically, so
/// a² = 5(I₂ + I₃ − I₁)/(2m) with I₁ ≤ I₂ ≤ I₃ about the a, b, c axes.
[[nodiscard]] Vec3 equivalent_ellipsoid_axes(const Vec3& principal_inertia, double mass);

struct ShapeDescriptors {
  Vec3 axes{};            ///< m, a ≥ b ≥ c
  double elongation = 1;  ///< b / a (Zingg): 1 for a sphere, smaller when elongated
  double flatness = 1;    ///< c / b: 1 for a sphere, smaller when flat
};

[[nodiscard]] ShapeDescriptors shape_descriptors(const Vec3& principal_inertia, double mass);

}  // namespace burrow::segment
