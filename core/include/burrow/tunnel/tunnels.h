#pragma once
// Stage 3: tunnels from which grains were removed when (notes/science.md §3;
// docs/algorithms.md "Tunnel detection").

#include <cstddef>
#include <span>
#include <vector>

#include "burrow/model/excavation.h"
#include "burrow/model/grain_table.h"
#include "burrow/model/tunnel.h"
#include "burrow/params/parameters.h"

namespace burrow::tunnel {

/// Re-derives everything below the knots of `tunnel` (at least 4 knots): `p.samples`
/// samples uniform in arc length with tangent and digging angle; at each, the cross section
/// of the removed grains' initial centroids (removed by the last frame) within
/// `p.cross_section_half_width_mm` of the normal plane and within four times that of the
/// sample point (so that another tunnel crossing the plane does not count), and seen from
/// it through dug space — every point of the line between them nearest to a removed grain
/// (so that a tunnel dug beside this one, behind the wall between them, does not count
/// either); the wall radius of each section against the kept grains in the same slab and
/// reach (tunnel::wall_radius, `p.wall_margin_mm`, `p.kept_grain_weight`); and per frame
/// of `excavation`, the tunnel-surface grains: kept grains within `p.surface_distance_mm` of
/// a grain removed by then that lies within four half-widths of the centreline.
void derive_tunnel(Tunnel& tunnel, const GrainTable& grains, const Excavation& excavation,
                   const TunnelParameters& p);

struct DetectionReport {
  std::size_t removed_grains = 0;
  std::size_t clusters = 0;          ///< over all frames
  std::size_t unassigned = 0;        ///< removed grains in groups smaller than p.min_grains
  std::size_t surface_clearing = 0;  ///< removed from the top layer: not tunnels
};

/// Finds the tunnels. Removed grains within `p.surface_layer_mm` of the sand's initial
/// surface (the highest grain centroid, removed or kept, within that distance
/// horizontally) are surface clearing, not tunnels, and are left out (0 keeps them). Then
/// per frame, the grains removed in it are clustered (k-means with k the
/// number of single-linkage groups, seeded at their means: two grains are linked when they
/// are within `p.cluster_link_mm` and every point of the line between them lies nearest to
/// a grain removed in some frame, so that the wall left standing between two tunnels dug
/// side by side keeps them apart); frame by frame each cluster continues the tunnel whose
/// front — its grains removed in its last `p.front_frames` active frames before this one —
/// holds a grain within `p.track_link_mm` of the cluster's centroid (the nearest such
/// tunnel), or starts a new one. A cluster whose grains lie nearest (within that link) to
/// where the fronts of two or more unbranched tunnels were heading — two or more grains
/// each — is one group of several tunnels' removals (tunnels crossing in the same frames):
/// it is split among them by k-means seeded at those headings (each front's last cluster
/// moved on as from the one before), when every part keeps two grains. Tunnels of fewer than
/// `p.min_grains` grains are dropped. A track's backbones are the centrelines of the
/// minimum spanning tree of its clusters' centroids (`tree_centrelines`, with
/// `p.min_branch_mm`, `p.min_climb_mm`, `p.junction_look_mm` and
/// `p.junction_max_turn_deg`): from the higher end of its longest path straight on at every
/// junction, then its branches, a branch going on across a centreline where a tunnel
/// crossed it (a backbone is its principal axis when shorter than a knot spacing). A
/// branch that starts at a junction is joined to another track's backbone that ends freely
/// within twice `p.track_link_mm` of it and arrives its way (within
/// `p.junction_max_turn_deg`): a tunnel that met another's front and went on in its track.
/// Each grain goes with the backbones of its track nearest it (all of them where equally
/// near). A tunnel's
/// grains are ordered by their projection onto its backbone, averaged in bins of that
/// parameter (three per knot span, at least two per knot; where the surface layer cuts the
/// first sections, in horizontal slabs below the cut instead), and a smoothed spline with
/// about one knot per `p.knot_spacing_mm` (at least 4) is fitted to the bin centres; branches of
/// one tree are then refitted twice, each grain going to the nearest fitted curve. Last,
/// unless `p.wall_fit_tolerance_mm` is 0 or the table holds only some of the kept grains
/// (kept-grain weight above 4), each curve is refitted as straight pieces against its walls
/// (`fit_straight_walls`, each removed grain counting for the curve nearest it), its knots
/// put along them about `p.wall_fit_knot_spacing_mm` apart.
/// Deterministic, and independent of the order of the grain rows.
[[nodiscard]] std::vector<Tunnel> detect_tunnels(const GrainTable& grains,
                                                 const Excavation& excavation,
                                                 const TunnelParameters& p,
                                                 DetectionReport* report = nullptr);

/// Each tunnel's radius (m) as one tube: the wall radius (tunnel::wall_radius, margin
/// `p.wall_margin_mm`, kept grains weighted by `p.kept_grain_weight` or its estimate) of the
/// distances from the tunnel's curve (its samples as a polyline) of its own removed grains
/// — each removed grain counts for the tunnel whose curve is nearest it — and of the kept
/// grains, all within four cross-section half-widths of the curve and below the surface
/// layer. Where the sections' wall radius sees another tunnel's grains (two tunnels that
/// cross), this does not. 0 for a tunnel with no grains of one kind near.
[[nodiscard]] std::vector<double> tube_radii(std::span<const Tunnel> tunnels,
                                             const GrainTable& grains, const Excavation& excavation,
                                             const TunnelParameters& p);

}  // namespace burrow::tunnel
