#pragma once
// The piecewise-linear structure of a tunnel: its straight stretches and their digging
// angles (the paper: ants dig piecewise-linearly at about the angle of repose).

#include <cstddef>
#include <span>
#include <vector>

#include "burrow/model/tunnel.h"

namespace burrow::tunnel {

/// The samples (in arc-length order) where a Douglas–Peucker simplification with `tolerance`
/// (m) cuts them: the first and last, and, top down, the one farthest from the chord of a
/// stretch while any lies farther than `tolerance` from it. Ascending.
[[nodiscard]] std::vector<std::size_t> douglas_peucker(std::span<const TunnelSample> samples,
                                                       double tolerance);

/// Splits the samples (in arc-length order) into straight stretches: a stretch is kept
/// when no sample lies farther than `tolerance` (m) from the chord between its ends,
/// otherwise it is split at the sample farthest from that chord (Douglas–Peucker, top
/// down). Each stretch's direction is the principal axis of its samples (pointing along
/// the tunnel); its digging angle asin |direction_z|. Stretches shorter than `min_length`
/// (m) are merged into the neighbour whose direction is closer.
[[nodiscard]] std::vector<TunnelSegment> straight_segments(std::span<const TunnelSample> samples,
                                                           double tolerance, double min_length);

}  // namespace burrow::tunnel
