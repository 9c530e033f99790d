#include "burrow/scene/colour_map.h"

#include <vtkColorTransferFunction.h>
#include <vtkLookupTable.h>

#include <array>
#include <vector>

#include "burrow/error.h"

namespace burrow::scene {

namespace {

struct Stop {
  double at;
  double r, g, b;
};

// Control points sampled from the published maps (matplotlib's viridis and inferno,
// Moreland's cool-warm); the table interpolates between them in RGB.
const std::vector<Stop>* stops_of(std::string_view name) {
  static const std::vector<Stop> viridis{
      {0.0, 0.267, 0.005, 0.329},   {0.125, 0.283, 0.141, 0.458}, {0.25, 0.254, 0.265, 0.530},
      {0.375, 0.207, 0.372, 0.553}, {0.5, 0.164, 0.471, 0.558},   {0.625, 0.128, 0.567, 0.551},
      {0.75, 0.135, 0.659, 0.518},  {0.875, 0.477, 0.821, 0.318}, {1.0, 0.993, 0.906, 0.144}};
  static const std::vector<Stop> inferno{
      {0.0, 0.001, 0.000, 0.014},   {0.125, 0.094, 0.047, 0.237}, {0.25, 0.258, 0.039, 0.406},
      {0.375, 0.416, 0.090, 0.433}, {0.5, 0.578, 0.148, 0.404},   {0.625, 0.736, 0.216, 0.330},
      {0.75, 0.865, 0.317, 0.226},  {0.875, 0.955, 0.490, 0.091}, {1.0, 0.988, 0.998, 0.645}};
  static const std::vector<Stop> coolwarm{{0.0, 0.230, 0.299, 0.754},
                                          {0.25, 0.552, 0.690, 0.996},
                                          {0.5, 0.865, 0.865, 0.865},
                                          {0.75, 0.958, 0.604, 0.482},
                                          {1.0, 0.706, 0.016, 0.150}};
  static const std::vector<Stop> grey{{0.0, 0.1, 0.1, 0.1}, {1.0, 0.95, 0.95, 0.95}};
  if (name == "viridis")
    return &viridis;
  if (name == "inferno")
    return &inferno;
  if (name == "coolwarm")
    return &coolwarm;
  if (name == "grey")
    return &grey;
  return nullptr;
}

}  // namespace

std::string colour_map_names() {
  return "viridis, inferno, coolwarm, grey";
}

vtkSmartPointer<vtkLookupTable> make_colour_map(std::string_view name, double low, double high) {
  const std::vector<Stop>* stops = stops_of(name);
  if (stops == nullptr) {
    throw ParameterError("colour map '" + std::string(name) + "' is unknown; expected one of " +
                         colour_map_names());
  }
  vtkNew<vtkColorTransferFunction> ramp;
  for (const Stop& s : *stops) {
    ramp->AddRGBPoint(s.at, s.r, s.g, s.b);
  }
  auto table = vtkSmartPointer<vtkLookupTable>::New();
  const int entries = 256;
  table->SetNumberOfTableValues(entries);
  for (int k = 0; k < entries; ++k) {
    std::array<double, 3> rgb{};
    ramp->GetColor(k / double(entries - 1), rgb.data());
    table->SetTableValue(k, rgb[0], rgb[1], rgb[2], 1.0);
  }
  table->SetTableRange(low, high > low ? high : low + 1);
  table->Build();
  return table;
}

}  // namespace burrow::scene
