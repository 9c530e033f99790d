#pragma once
// Colour maps for values drawn on grains and force chains.

#include <vtkSmartPointer.h>

#include <string>
#include <string_view>

class vtkLookupTable;

namespace burrow::scene {

/// "viridis", "inferno", "coolwarm" or "grey": a 256-entry table over [low, high]
/// (perceptually ordered; coolwarm diverging). Throws ParameterError naming the choices.
[[nodiscard]] vtkSmartPointer<vtkLookupTable> make_colour_map(std::string_view name, double low,
                                                              double high);

/// The names make_colour_map accepts, comma-separated (for help texts).
[[nodiscard]] std::string colour_map_names();

}  // namespace burrow::scene
