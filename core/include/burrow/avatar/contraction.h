#pragma once
// Uniform contraction of avatars that overlap a neighbour too much (notes/science.md §1:
// segmentation errors leave grains interpenetrating, which the simulation would turn into
// explosive contact forces).

#include <cstdint>
#include <vector>

#include "burrow/model/avatar.h"
#include "burrow/model/contact_list.h"

namespace burrow::avatar {

/// The deepest penetration (m) of the nodes of avatar `a` into the level set of avatar
/// `b`, both placed in the world by their centre of mass and orientation; 0 when none
/// penetrates. Nodes outside b's grid do not count.
[[nodiscard]] double penetration(const AvatarView& a, const AvatarView& b);

/// Scales avatar `index` about its centre of mass by `factor` (0 < factor ≤ 1): grid
/// spacing and origin, φ and nodes by factor, mass by factor³, inertia by factor⁵.
void scale_avatar(AvatarSet& avatars, std::size_t index, double factor);

struct ContractionResult {
  std::vector<std::uint32_t> contracted;  ///< grain ids, ascending
  std::size_t pairs_checked = 0;
  double worst_overlap_before = 0;  ///< m, largest pair penetration found
  double worst_overlap_after = 0;   ///< m
};

/// For every pair of `contacts` (both grains having avatars), measures the mutual
/// penetration δ = max(penetration(a, b), penetration(b, a)); when δ exceeds
/// `max_overlap_fraction` × the smaller bounding radius, both grains are contracted
/// uniformly, each by half the excess at the point of deepest contact, repeating up to
/// four times until the pair is within the limit. Pairs are visited in the list's order
/// (sorted), so the result is deterministic.
ContractionResult contract_overlapping(AvatarSet& avatars, const ContactList& contacts,
                                       double max_overlap_fraction);

}  // namespace burrow::avatar
