#include "burrow/model/porosity_queries.h"

#include <cmath>
#include <cstdint>
#include <limits>

namespace burrow {

double porosity_at(const PorosityField& field, Vec3 point) {
  constexpr double none = std::numeric_limits<double>::quiet_NaN();
  if (!field.measured() || field.porosity.empty())
    return none;
  std::int64_t index[3];
  for (int a = 0; a < 3; ++a) {
    if (!(field.step[a] > 0))
      return none;
    // Window k covers [centre_k − step/2, centre_k + step/2): the nearest centre.
    const double k = std::floor((point[a] - field.origin[a]) / field.step[a] + 0.5);
    if (!(k >= 0 && k < static_cast<double>(field.dims[a])))
      return none;
    index[a] = static_cast<std::int64_t>(k);
  }
  const auto i =
      static_cast<std::size_t>(index[0] + field.dims[0] * (index[1] + field.dims[1] * index[2]));
  return i < field.porosity.size() ? static_cast<double>(field.porosity[i]) : none;
}

std::vector<PorosityLayer> porosity_by_height(const PorosityField& field) {
  std::vector<PorosityLayer> layers;
  const std::size_t per_layer = static_cast<std::size_t>(field.dims[0] * field.dims[1]);
  if (!field.measured() || per_layer == 0 ||
      field.porosity.size() != per_layer * static_cast<std::size_t>(field.dims[2]))
    return layers;
  for (std::int64_t k = 0; k < field.dims[2]; ++k) {
    PorosityLayer layer;
    layer.z = field.origin[2] + static_cast<double>(k) * field.step[2];
    double sum = 0;
    for (std::size_t i = 0; i < per_layer; ++i) {
      const float value = field.porosity[static_cast<std::size_t>(k) * per_layer + i];
      if (!std::isnan(value)) {
        sum += value;
        ++layer.windows;
      }
    }
    if (layer.windows == 0)
      continue;
    layer.porosity = sum / static_cast<double>(layer.windows);
    layers.push_back(layer);
  }
  return layers;
}

}  // namespace burrow
