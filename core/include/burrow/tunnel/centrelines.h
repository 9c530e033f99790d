#pragma once
// The centrelines of a tunnel's tree: which paths through the cluster centres of one track
// are tunnels (a main one, branches, tunnels that cross, tunnels whose bottoms met).

#include <span>
#include <vector>

#include "burrow/model/types.h"
#include "burrow/params/parameters.h"

namespace burrow::tunnel {

/// How `tree_centrelines` reads a tree (lengths in m); `centreline_rules` gives them from
/// the tunnel parameters.
struct CentrelineRules {
  double min_branch = 0;  ///< a branch this long is a tunnel of its own
  double min_climb = 0;   ///< a centreline climbing again by this much is two tunnels
  double look = 0;        ///< directions at a junction are taken over this length of each arm
  /// A branch goes on across a centreline into an arm that turns less than this from it
  /// (the cosine of the largest turn).
  double max_turn_cos = 1;
};

/// The rules of `p.min_branch_mm`, `p.min_climb_mm`, `p.junction_look_mm` and
/// `p.junction_max_turn_deg`.
[[nodiscard]] CentrelineRules centreline_rules(const TunnelParameters& p);

/// The centrelines of one track's cluster centres (`points`, in frame order), through
/// their Euclidean minimum spanning tree; each is a path of the points.
///
/// - The first starts at the higher end of the tree's longest path (or at the highest
///   point, when that lies more than `min_branch` along the tree from both ends of it: two
///   tunnels from nearby mouths) and goes straight on at every junction. Of the arms that
///   reach at least half as far as the farthest one (and half `look`), it takes the one
///   whose direction — from the junction to where the arm has gone `look` — turns least
///   from the direction it came in over `look`. Two tunnels that cross make an X in the
///   tree, and its longest path often turns there from one into the other.
/// - Then, while a point lies at least `min_branch` (along the tree) from every centreline
///   so far, the path to the farthest such point is one more: from where it leaves them (a
///   branch), or from its own first point off them when it leaves them within
///   `min_branch` of the highest point (a second tunnel dug from a nearby mouth, which the
///   tree joined to the first near the surface). A branch goes on across the centreline it
///   meets into an arm that leaves the centrelines within `look` of there, reaches `look`
///   and turns from it less than `max_turn_cos` allows (the second tunnel of an X, whose
///   far side is otherwise too short a branch to keep); it then runs from its higher end.
///   Shorter side branches are dropped.
/// - A centreline that climbs again by `min_climb` after its lowest point is cut there
///   into two, each from its top (two tunnels dug down whose bottoms met).
///
/// `points` must be finite (`detect_tunnels` refuses non-finite centroids before this).
/// Deterministic for a given order of `points`.
[[nodiscard]] std::vector<std::vector<Vec3>> tree_centrelines(std::span<const Vec3> points,
                                                              const CentrelineRules& rules);

}  // namespace burrow::tunnel
