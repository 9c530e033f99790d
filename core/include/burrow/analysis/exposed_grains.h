#pragma once
// Which grains of a packing can be seen from outside it: what a 3D view must draw while
// the grains are opaque. At 60,000 grains most are buried under others; drawing only
// those that can be seen keeps the view interactive on a software renderer.

#include <cstdint>
#include <span>
#include <vector>

#include "burrow/model/types.h"

namespace burrow::analysis {

/// Per grain: 1 when it may be visible from outside the packing. `centres` are the grains'
/// centres (m), `solid[k]` marks those present (others are ignored, and leave room the eye
/// can reach), `diameter` a typical grain diameter (m).
///
/// The space around the grains is a grid of cells 1.5 diameters wide, with a one-cell
/// margin. A cell holding the centre of a present grain is solid (a dense packing leaves
/// about 2 % of such cells empty, far below the 31 % at which empty cells would connect
/// into the interior). The outside is every empty cell connected (6-neighbours) to the
/// margin. A grain is exposed when its cell or one of its 26 neighbours is outside or
/// (with `near_absent`) holds an absent grain: the walls of a tunnel whose grains were
/// removed. Conservative for opaque grains: what it leaves out lies at least 1.5 diameters
/// below every open surface, behind the grains that are drawn, from every viewpoint.
[[nodiscard]] std::vector<std::uint8_t> exposed_grains(std::span<const Vec3> centres,
                                                       std::span<const std::uint8_t> solid,
                                                       double diameter, bool near_absent = true);

}  // namespace burrow::analysis
