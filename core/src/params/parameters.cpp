#include "burrow/params/parameters.h"

#include <cmath>
#include <numbers>

namespace burrow {

double capillary_bond_strength(const BondParameters& bonds) {
  const double d = bonds.grain_diameter_mm * 1e-3;
  const double shape =
      2.0 - std::pow((8.0 / 9.0) * bonds.water_content * bonds.specific_gravity, 0.25);
  return std::numbers::pi / 2.0 * bonds.surface_tension * d * shape;
}

}  // namespace burrow
