#pragma once
// Where a tunnel's wall stands in one cross section: the radius at which its removed grains
// give way to the kept ones (docs/algorithms.md "Wall radius").

#include <span>

namespace burrow::tunnel {

/// The radius ρ (m) of the circle about a cross section's centre that best separates the
/// section's removed grains from the kept grains around it, given their distances from the
/// centre in the section plane (`inside`: removed, `outside`: kept). ρ minimises
///
///     E(ρ) = Σ_inside max(0, d − ρ + margin)² + outside_weight · Σ_outside max(0, ρ + margin −
///     d)²,
///
/// a squared hinge on each side of the wall: a removed grain within `margin` (m) of the wall
/// or beyond it pushes the wall out, a kept one pulls it in. E is convex and piecewise
/// quadratic, and ρ is its exact minimiser; where E is flat at its minimum (the two sets lie
/// more than two margins apart) ρ is the middle of that interval. `outside_weight` counts
/// each kept grain for that many (DugSpace::kept_grain_weight: 7 for a table that holds one
/// kept grain in seven). 0 when either set is empty: without kept grains around, nothing
/// says where the wall is. Independent of the order of the distances.
[[nodiscard]] double wall_radius(std::span<const double> inside, std::span<const double> outside,
                                 double margin, double outside_weight = 1);

}  // namespace burrow::tunnel
