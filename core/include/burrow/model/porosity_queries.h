#pragma once
// What the app and scripts ask of a porosity field: the value at a point, and the profile
// by height.

#include <cstddef>
#include <vector>

#include "burrow/model/porosity_field.h"
#include "burrow/model/types.h"

namespace burrow {

/// The porosity of the window whose centre is nearest `point` (m, reference-scan world
/// frame); NaN outside the field, in a window with less than half sand, or when the field
/// was not measured.
[[nodiscard]] double porosity_at(const PorosityField& field, Vec3 point);

/// One layer of windows: its centre height (m), the mean porosity of its windows that have
/// a value, and how many those are.
struct PorosityLayer {
  double z = 0;
  double porosity = 0;
  std::size_t windows = 0;
};
/// The field's mean porosity per layer of windows, bottom to top; layers without a value
/// are left out.
[[nodiscard]] std::vector<PorosityLayer> porosity_by_height(const PorosityField& field);

}  // namespace burrow
