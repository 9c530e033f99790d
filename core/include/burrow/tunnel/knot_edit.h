#pragma once
// Hand edits of a tunnel's spline knots, shared by `burrow-cli knots` and the app's knot
// editor, so that both refuse the same edits with the same messages and re-derive the
// tunnel the same way.

#include <cstddef>
#include <cstdint>
#include <span>

#include "burrow/model/excavation.h"
#include "burrow/model/grain_table.h"
#include "burrow/model/project.h"
#include "burrow/model/tunnel.h"
#include "burrow/params/parameters.h"

namespace burrow::tunnel {

struct KnotEdit {
  enum class Kind : std::uint8_t { move, insert, remove, lock, unlock };
  Kind kind = Kind::move;
  /// move/remove: the knot (from 0); insert: the index the new knot takes (0..knots).
  std::size_t knot = 0;
  Vec3 position{0, 0, 0};  ///< m, where the knot goes (move, insert)
};

/// Applies `edit` to `tunnel` and re-derives everything below its knots (derive_tunnel).
/// Throws ParameterError naming the tunnel and what was expected, leaving `tunnel` as it
/// was, for: a knot edit of a locked tunnel, a knot index out of range, a non-finite
/// coordinate, or a deletion that would leave fewer than the 4 knots a cubic spline needs.
void apply_knot_edit(Tunnel& tunnel, const KnotEdit& edit, const GrainTable& grains,
                     const Excavation& excavation, const TunnelParameters& p);

/// Restamps the `tunnels` stage of `project` (now, its parameters) with the input
/// "hand-edited knots" added once: the knots are the user's, so stages that depend on the
/// tunnels show as out of date (Project::stale_stages).
void record_hand_edit(Project& project);

/// The parameter t ∈ [0, 1] of the point of the spline with control points `knots` (≥ 4)
/// nearest `point`: the nearest of 64 samples per span, refined by golden-section search
/// on the neighbouring interval (exact to ~1e-9 of a span where the distance is convex
/// there).
[[nodiscard]] double nearest_parameter(std::span<const Vec3> knots, const Vec3& point);

/// Where a knot added on the curve at parameter t goes among `knot_count` (≥ 4) knots:
/// between the two control points that weigh most on the curve there (those of the middle
/// of t's span), so the curve changes where the user clicked and the knots keep their
/// order along the tunnel.
[[nodiscard]] std::size_t knot_insertion_index(std::size_t knot_count, double t);

}  // namespace burrow::tunnel
