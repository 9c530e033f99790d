#include "burrow/tunnel/tunnels.h"
#include "burrow/tunnel/straight_segments.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <unordered_map>

#include "burrow/error.h"
#include "burrow/tunnel/centrelines.h"
#include "burrow/tunnel/cross_section.h"
#include "burrow/tunnel/dug_space.h"
#include "burrow/tunnel/spline.h"
#include "burrow/tunnel/wall_fit.h"
#include "burrow/tunnel/wall_radius.h"

namespace burrow::tunnel {

namespace {

using Eigen::Vector3d;

Vector3d vec(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

Vec3 vec3(const Vector3d& v) {
  return {v[0], v[1], v[2]};
}

// A uniform hash grid of points for radius queries.
class PointGrid {
 public:
  PointGrid(double cell) : cell_(cell) {}
  void insert(std::size_t id, const Vector3d& p) { cells_[key(p, 0, 0, 0)].push_back({id, p}); }
  template <typename F>
  void near(const Vector3d& p, F&& visit) const {
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(p, dx, dy, dz));
          if (it != cells_.end())
            for (const auto& [id, q] : it->second)
              visit(id, q);
        }
  }

 private:
  std::uint64_t key(const Vector3d& p, int dx, int dy, int dz) const {
    const auto ix = static_cast<std::int64_t>(std::floor(p[0] / cell_)) + dx;
    const auto iy = static_cast<std::int64_t>(std::floor(p[1] / cell_)) + dy;
    const auto iz = static_cast<std::int64_t>(std::floor(p[2] / cell_)) + dz;
    return (std::uint64_t(ix & 0x1FFFFF) << 42) | (std::uint64_t(iy & 0x1FFFFF) << 21) |
           std::uint64_t(iz & 0x1FFFFF);
  }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::pair<std::size_t, Vector3d>>> cells_;
};

std::size_t find(std::vector<std::size_t>& parent, std::size_t i) {
  while (parent[i] != i)
    i = parent[i] = parent[parent[i]];
  return i;
}

struct Cluster {
  std::vector<std::size_t> rows;
  Vector3d centre = Vector3d::Zero();
};

// Lloyd's k-means of the rows' centroids from `centres` (moved to the means); per row, its
// centre's index. Ties go to the lower index: the result does not depend on the rows' order.
std::vector<std::size_t> lloyd(const std::vector<std::size_t>& rows, const GrainTable& grains,
                               std::vector<Vector3d>& centres) {
  const std::size_t n = rows.size();
  std::vector<std::size_t> assignment(n, 0);
  for (int iteration = 0; iteration < 20; ++iteration) {
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      const Vector3d p = vec(grains.centroid[rows[i]]);
      std::size_t best = 0;
      for (std::size_t c = 1; c < centres.size(); ++c)
        if ((p - centres[c]).squaredNorm() < (p - centres[best]).squaredNorm())
          best = c;
      changed |= iteration == 0 || best != assignment[i];
      assignment[i] = best;
    }
    if (!changed)
      break;
    std::vector<Vector3d> sum(centres.size(), Vector3d::Zero());
    std::vector<std::size_t> count(centres.size(), 0);
    for (std::size_t i = 0; i < n; ++i) {
      sum[assignment[i]] += vec(grains.centroid[rows[i]]);
      ++count[assignment[i]];
    }
    for (std::size_t c = 0; c < centres.size(); ++c)
      if (count[c] > 0)
        centres[c] = sum[c] / double(count[c]);
  }
  return assignment;
}

// Single-linkage groups of the frame's removed grains: linked when closer than `link` with
// the line between them through dug space (two tunnels dug side by side stay apart). Dug
// space is what was removed in any frame, not only by this one: the ants do not clear a
// front in one go, and a frame's removals along one tunnel are not to be split by grains
// that go a frame later. Then Lloyd's k-means seeded at the groups' means.
std::vector<Cluster> cluster_frame(const std::vector<std::size_t>& rows, const GrainTable& grains,
                                   const DugSpace& dug, double link) {
  const std::size_t n = rows.size();
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  PointGrid grid(link);
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3d p = vec(grains.centroid[rows[i]]);
    grid.near(p, [&](std::size_t j, const Vector3d& q) {
      // From the earlier row (smaller id) to the later: the same line whatever the order.
      if ((p - q).norm() <= link && find(parent, i) != find(parent, j) &&
          dug.line_is_dug(vec3(q), vec3(p), link / 14))
        parent[find(parent, i)] = find(parent, j);
    });
    grid.insert(i, p);
  }
  std::vector<Vector3d> centres;
  std::unordered_map<std::size_t, std::size_t> index_of_root;
  std::vector<std::size_t> counts;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = find(parent, i);
    auto [it, inserted] = index_of_root.try_emplace(r, centres.size());
    if (inserted) {
      centres.push_back(Vector3d::Zero());
      counts.push_back(0);
    }
    centres[it->second] += vec(grains.centroid[rows[i]]);
    ++counts[it->second];
  }
  for (std::size_t c = 0; c < centres.size(); ++c)
    centres[c] /= double(counts[c]);
  const std::vector<std::size_t> assignment = lloyd(rows, grains, centres);
  std::vector<Cluster> out(centres.size());
  for (std::size_t i = 0; i < n; ++i)
    out[assignment[i]].rows.push_back(rows[i]);
  std::vector<Cluster> kept;
  for (std::size_t c = 0; c < out.size(); ++c) {
    if (out[c].rows.empty())
      continue;
    out[c].centre = centres[c];
    kept.push_back(std::move(out[c]));
  }
  // Largest first, ties by smallest grain id: independent of the rows' order.
  std::sort(kept.begin(), kept.end(), [&](const Cluster& a, const Cluster& b) {
    return a.rows.size() != b.rows.size() ? a.rows.size() > b.rows.size()
                                          : grains.id[a.rows.front()] < grains.id[b.rows.front()];
  });
  return kept;
}

// Arc-length position (m) of the projection of p onto a polyline.
double project_onto(const std::vector<Vector3d>& line, const Vector3d& p) {
  double best = std::numeric_limits<double>::infinity(), at = 0, walked = 0;
  for (std::size_t k = 0; k + 1 < line.size(); ++k) {
    const Vector3d d = line[k + 1] - line[k];
    const double length = d.norm();
    const double t =
        length > 0 ? std::clamp((p - line[k]).dot(d) / (length * length), 0.0, 1.0) : 0;
    const double distance = (line[k] + t * d - p).squaredNorm();
    if (distance < best)
      best = distance, at = walked + t * length;
    walked += length;
  }
  return at;
}

// Distance (m) from p to a polyline.
double distance_to(const std::vector<Vector3d>& line, const Vector3d& p) {
  if (line.size() == 1)
    return (line[0] - p).norm();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < line.size(); ++k) {
    const Vector3d d = line[k + 1] - line[k];
    const double length2 = d.squaredNorm();
    const double t = length2 > 0 ? std::clamp((p - line[k]).dot(d) / length2, 0.0, 1.0) : 0;
    best = std::min(best, (line[k] + t * d - p).norm());
  }
  return best;
}

// derive_tunnel, with the dug space of `grains` and `excavation` built once by the caller
// (detect_tunnels derives every tunnel it finds).
void derive_in(Tunnel& tunnel, const GrainTable& grains, const Excavation& excavation,
               const TunnelParameters& p, const DugSpace& dug_space) {
  if (tunnel.knots.size() < 4)
    throw ParameterError("tunnel " + std::to_string(tunnel.id) + ": " +
                         std::to_string(tunnel.knots.size()) + " knots; at least 4 expected");
  tunnel.samples = sample_by_arc_length(tunnel.knots, static_cast<std::size_t>(p.samples));
  const double half = p.cross_section_half_width_mm * 1e-3;
  const double reach = 4 * half;
  std::vector<Vec3> removed;
  std::vector<std::size_t> removed_rows;
  for (std::size_t r = 0; r < grains.size(); ++r)
    if (r < excavation.removal_frame.size() && excavation.removal_frame[r] >= 0) {
      removed.push_back(grains.centroid[r]);
      removed_rows.push_back(r);
    }
  PointGrid removed_grid(reach);
  for (std::size_t k = 0; k < removed.size(); ++k)
    removed_grid.insert(k, vec(removed[k]));
  const double margin = p.wall_margin_mm * 1e-3;
  const double kept_weight = kept_grain_weight(p.kept_grain_weight, dug_space);
  std::vector<Vec3> near;
  std::vector<std::uint32_t> around;
  std::vector<double> inside, outside;
  for (TunnelSample& s : tunnel.samples) {
    near.clear();
    inside.clear();
    outside.clear();
    const Vector3d o = vec(s.position), t = vec(s.tangent).normalized();
    const auto in_plane = [&](const Vector3d& q) { return (q - o - (q - o).dot(t) * t).norm(); };
    removed_grid.near(o, [&](std::size_t k, const Vector3d& q) {
      if (dug_space.in_section(s.position, vec3(t), vec3(q), half, reach)) {
        near.push_back(removed[k]);
        inside.push_back(in_plane(q));
      }
    });
    around.clear();
    dug_space.grains_within(s.position, reach, around);
    for (const std::uint32_t g : around)
      if (const Vector3d q = vec(dug_space.point(g));
          !dug_space.removed(g) && std::abs((q - o).dot(t)) <= half)
        outside.push_back(in_plane(q));
    const CrossSection section = cross_section(near, s.position, s.tangent, half);
    s.radius = section.radius;
    s.aspect_ratio = section.eigenvalue_ratio;
    s.moment_radius = section.moment_radius;
    s.wall_radius = wall_radius(inside, outside, margin, kept_weight);
  }
  tunnel.segments =
      straight_segments(tunnel.samples, p.straight_tolerance_mm * 1e-3, p.min_straight_mm * 1e-3);
  // Removed grains of this tunnel: within the reach of its centreline.
  std::vector<char> of_tunnel(grains.size(), 0);
  PointGrid sample_grid(reach);
  for (std::size_t i = 0; i < tunnel.samples.size(); ++i)
    sample_grid.insert(i, vec(tunnel.samples[i].position));
  for (std::size_t k = 0; k < removed.size(); ++k) {
    bool close = false;
    sample_grid.near(vec(removed[k]), [&](std::size_t, const Vector3d& q) {
      close = close || (q - vec(removed[k])).norm() <= reach;
    });
    of_tunnel[removed_rows[k]] = close ? 1 : 0;
  }
  tunnel.surface_grains.clear();
  tunnel.surface_offsets.assign(1, 0);
  // A grain is a surface grain from the first frame at which one of the tunnel's grains
  // within the surface distance is gone, until it is gone itself: one neighbour query per
  // grain, then a comparison per frame.
  const double surface = p.surface_distance_mm * 1e-3;
  PointGrid dug(std::max(surface, 1e-9));
  for (std::size_t r = 0; r < grains.size(); ++r)
    if (of_tunnel[r])
      dug.insert(r, vec(grains.centroid[r]));
  constexpr std::int32_t never = std::numeric_limits<std::int32_t>::max();
  std::vector<std::int32_t> exposed(grains.size(), never);
  for (std::size_t r = 0; r < grains.size(); ++r) {
    const Vector3d c = vec(grains.centroid[r]);
    dug.near(c, [&](std::size_t q, const Vector3d& x) {
      if (q != r && (x - c).norm() <= surface)
        exposed[r] = std::min(exposed[r], excavation.removal_frame[q]);
    });
  }
  for (const std::int32_t frame : excavation.frame_indices) {
    for (std::size_t r = 0; r < grains.size(); ++r) {
      const std::int32_t gone = excavation.removal_frame[r];
      if (exposed[r] <= frame && (gone < 0 || gone > frame))
        tunnel.surface_grains.push_back(static_cast<std::uint32_t>(r));
    }
    tunnel.surface_offsets.push_back(tunnel.surface_grains.size());
  }
  // Per sample: the last frame's surface grains in its cross section's slab.
  const std::size_t frames = tunnel.surface_offsets.size() - 1;
  PointGrid last(reach);
  if (frames > 0)
    for (std::uint64_t k = tunnel.surface_offsets[frames - 1]; k < tunnel.surface_offsets[frames];
         ++k)
      last.insert(tunnel.surface_grains[k], vec(grains.centroid[tunnel.surface_grains[k]]));
  for (TunnelSample& s : tunnel.samples) {
    const Vector3d o = vec(s.position), t = vec(s.tangent);
    std::uint32_t count = 0;
    last.near(o, [&](std::size_t, const Vector3d& x) {
      count += (x - o).norm() <= reach && std::abs((x - o).dot(t)) <= half ? 1 : 0;
    });
    s.surface_grain_count = count;
  }
}

}  // namespace

void derive_tunnel(Tunnel& tunnel, const GrainTable& grains, const Excavation& excavation,
                   const TunnelParameters& p) {
  derive_in(tunnel, grains, excavation, p, DugSpace(grains, excavation));
}

namespace {

// Each row goes with the centrelines nearest it (all of them where they are equally near,
// as along a shared part).
template <typename Branch>
void assign_to_nearest(const std::vector<std::size_t>& rows, const GrainTable& grains,
                       std::vector<Branch>& branches) {
  for (Branch& b : branches)
    b.rows.clear();
  std::vector<double> d(branches.size());
  for (const std::size_t r : rows) {
    for (std::size_t k = 0; k < branches.size(); ++k)
      d[k] = distance_to(branches[k].line, vec(grains.centroid[r]));
    const double nearest = *std::min_element(d.begin(), d.end());
    for (std::size_t k = 0; k < branches.size(); ++k)
      if (d[k] <= nearest + 1e-9)
        branches[k].rows.push_back(r);
  }
}

// A fitted centreline as a polyline of 64 points, from its start.
std::vector<Vector3d> curve_polyline(const std::vector<Vec3>& knots) {
  std::vector<Vector3d> line;
  for (int i = 0; i <= 63; ++i) {
    const Vec3 x = evaluate_spline(knots, double(i) / 63).position;
    line.emplace_back(x[0], x[1], x[2]);
  }
  return line;
}

// Where the surface layer cuts a descending tunnel's first sections, the grains left below
// it are the lower part of each section: the bin means there sit below the axis and the
// curve starts too flat (docs/algorithms.md "Sections cut by the surface layer"). A
// horizontal slab below the cut holds a whole section of the tube, since the cut is
// horizontal too, and its mean lies on the axis at the slab's mid-height. So the bins before
// the first whose mean lies a tunnel radius below the cut are replaced by the means of
// horizontal slabs (half a bin thick) from the cut down to that bin. `order` holds the
// grains' (parameter, row), sorted; `cut_height` per row the height of the layer's floor
// above it (empty: no layer). Left as they are where the tunnel runs on below the cut for
// more than six radii before it is a radius below it (a horizontal stretch: slabs would
// fold it into one point), or where that takes more than a third of the tunnel.
void replace_cut_top(const std::vector<std::pair<double, std::size_t>>& order,
                     const GrainTable& grains, const std::vector<double>& cut_height,
                     const std::vector<Vector3d>& line, double length, std::size_t bins,
                     std::vector<Vec3>& centres, std::vector<double>& centre_parameters) {
  if (cut_height.empty() || centres.size() < 2)
    return;
  double z_top = -std::numeric_limits<double>::infinity(), squares = 0;
  for (const auto& [t, r] : order) {
    z_top = std::max(z_top, grains.centroid[r][2]);
    const double d = distance_to(line, vec(grains.centroid[r]));
    squares += d * d;
  }
  // Points filling a disc lie at an RMS distance of radius/√2 from its centre.
  const double radius = std::sqrt(2 * squares / double(order.size()));
  // The cut: the lowest layer floor over the tunnel's top (the floor follows the surface).
  double cut = std::numeric_limits<double>::infinity();
  for (const auto& [t, r] : order)
    if (grains.centroid[r][2] >= z_top - radius && std::isfinite(cut_height[r]))
      cut = std::min(cut, cut_height[r]);
  if (!std::isfinite(cut) || !(radius > 0))
    return;
  std::size_t first_whole = 0;
  while (first_whole < centres.size() && centres[first_whole][2] > cut - radius)
    ++first_whole;
  if (first_whole == 0 || first_whole == centres.size() || centre_parameters[first_whole] > 1.0 / 3)
    return;
  double arc = 0;
  for (std::size_t b = 1; b <= first_whole; ++b)
    arc += (vec(centres[b]) - vec(centres[b - 1])).norm();
  if (arc > 6 * radius)
    return;
  const double t_switch = centre_parameters[first_whole];
  const double z_switch = centres[first_whole][2];
  const double slab = 0.5 * length / double(bins);
  // The top's grains: `order` is sorted by parameter.
  const auto top_end = std::partition_point(order.begin(), order.end(), [&](const auto& e) {
    return e.first <= t_switch + 1.0 / double(bins);
  });
  std::vector<std::pair<double, Vec3>> merged;  // (parameter, centre)
  for (double upper = cut; upper > z_switch; upper -= slab) {
    Vector3d sum = Vector3d::Zero();
    double t_sum = 0;
    std::size_t count = 0;
    for (auto it = order.begin(); it != top_end; ++it) {
      const auto& [t, r] = *it;
      const double z = grains.centroid[r][2];
      if (z <= upper && z > upper - slab) {
        sum += vec(grains.centroid[r]);
        t_sum += t;
        ++count;
      }
    }
    if (count < 2)
      continue;
    sum /= double(count);
    merged.push_back({t_sum / double(count), {sum[0], sum[1], sum[2]}});
  }
  if (merged.empty())
    return;
  for (std::size_t b = first_whole; b < centres.size(); ++b)
    merged.push_back({centre_parameters[b], centres[b]});
  std::stable_sort(merged.begin(), merged.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  // The curve begins at the first slab. The slabs leave out the grains above the cut, so
  // the backbone starts above them; a parameter range from there would carry the curve on
  // past its data, and the refits (which follow the fitted curve) would lengthen it again.
  const double t_first = merged.front().first, t_last = merged.back().first;
  if (!(t_last > t_first))
    return;
  centres.clear();
  centre_parameters.clear();
  for (const auto& [t, c] : merged) {  // sorted, so the mapped parameters ascend
    centres.push_back(c);
    centre_parameters.push_back((t - t_first) / (t_last - t_first) * t_last);
  }
}

// The spline through a tunnel's grains, ordered along `line` (from its start): knots about
// `spacing` apart (at least 4, at most one per 8 grains), fitted with the P-spline penalty
// `smoothing` to the grains' mean positions in bins of the line's parameter. Empty when the
// grains hold too few distinct places along it.
std::vector<Vec3> fit_centreline(const std::vector<std::size_t>& rows, std::vector<Vector3d> line,
                                 const GrainTable& grains, const std::vector<double>& cut_height,
                                 double spacing, double smoothing) {
  double length = 0;
  for (std::size_t k = 1; k < line.size(); ++k)
    length += (line[k] - line[k - 1]).norm();
  if (length < spacing) {
    // One place: the principal axis of its grains, from the higher end.
    Vector3d mean = Vector3d::Zero();
    for (const std::size_t r : rows)
      mean += vec(grains.centroid[r]);
    mean /= double(rows.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const std::size_t r : rows) {
      const Vector3d d = vec(grains.centroid[r]) - mean;
      cov += d * d.transpose();
    }
    Vector3d axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(2);
    if (axis[2] > 0)
      axis = -axis;  // downwards from the mouth
    double lo = 0, hi = 0;
    for (const std::size_t r : rows) {
      const double s = (vec(grains.centroid[r]) - mean).dot(axis);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    line = {mean + lo * axis, mean + hi * axis};
    length = hi - lo;
  }
  if (!(length > 0))
    return {};
  std::vector<std::pair<double, std::size_t>> order;
  for (const std::size_t r : rows)
    order.push_back({project_onto(line, vec(grains.centroid[r])) / length, r});
  std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
    return a.first != b.first ? a.first < b.first : grains.id[a.second] < grains.id[b.second];
  });
  std::vector<Vec3> points;
  std::vector<double> parameters;
  for (const auto& [t, r] : order) {
    points.push_back(grains.centroid[r]);
    parameters.push_back(t);
  }
  // Parameters must be increasing for the fit; equal ones are spread by a hair.
  for (std::size_t i = 1; i < parameters.size(); ++i)
    parameters[i] = std::max(parameters[i], parameters[i - 1]);
  // The centreline through the cross sections: the grains' mean position in bins of the
  // backbone parameter, about three bins per knot span; empty bins are skipped and the
  // P-spline penalty bridges them.
  const auto knots_wanted = static_cast<std::size_t>(std::llround(length / spacing)) + 1;
  const std::size_t knot_count =
      std::clamp<std::size_t>(knots_wanted, 4, std::max<std::size_t>(4, points.size() / 8));
  const std::size_t bins = std::max<std::size_t>(3 * (knot_count - 3), 2 * knot_count);
  std::vector<Vec3> centres;
  std::vector<double> centre_parameters;
  for (std::size_t b = 0, i = 0; b < bins; ++b) {
    const double end = double(b + 1) / double(bins);
    Vector3d sum = Vector3d::Zero();
    double t_sum = 0;
    std::size_t count = 0;
    for (; i < points.size() && (parameters[i] < end || b + 1 == bins); ++i, ++count) {
      sum += vec(points[i]);
      t_sum += parameters[i];
    }
    if (count == 0)
      continue;
    sum /= double(count);
    centres.push_back({sum[0], sum[1], sum[2]});
    centre_parameters.push_back(t_sum / double(count));
  }
  replace_cut_top(order, grains, cut_height, line, length, bins, centres, centre_parameters);
  if (centres.size() < knot_count)
    return {};
  return fit_spline(centres, knot_count, std::span<const double>(centre_parameters), smoothing);
}

// Per row, the floor of the sand's surface layer above it: the highest centroid within
// `layer` horizontally, less `layer` (a removed grain above it is surface clearing); NaN for
// kept rows unless `kept_rows`. Empty when there is no layer.
std::vector<double> layer_floors(const GrainTable& grains, const Excavation& excavation,
                                 double layer, bool kept_rows) {
  if (layer <= 0)
    return {};
  std::vector<double> floor(grains.size(), std::numeric_limits<double>::quiet_NaN());
  PointGrid columns(layer);
  for (std::size_t r = 0; r < grains.size(); ++r) {
    const Vec3& c = grains.centroid[r];
    columns.insert(r, {c[0], c[1], 0});
  }
  for (std::size_t r = 0; r < grains.size(); ++r) {
    const bool removed = r < excavation.removal_frame.size() && excavation.removal_frame[r] >= 0;
    if (!removed && !kept_rows)
      continue;
    const Vec3& c = grains.centroid[r];
    double top = c[2];
    columns.near({c[0], c[1], 0}, [&](std::size_t q, const Vector3d& x) {
      if (std::hypot(x[0] - c[0], x[1] - c[1]) <= layer)
        top = std::max(top, grains.centroid[q][2]);
    });
    floor[r] = top - layer;
  }
  return floor;
}

// The grains within `reach` of polylines `lines`, the surface layer (rows above their
// `floor`) left out: each removed grain goes to the line nearest it, each kept grain to every
// line it is near. Per line, the rows and their distances from it.
struct GrainsAround {
  std::vector<std::size_t> rows;
  std::vector<double> distances;
};
struct LinesGrains {
  std::vector<GrainsAround> removed, kept;
};
LinesGrains grains_around(const std::vector<std::vector<Vector3d>>& lines, const GrainTable& grains,
                          const Excavation& excavation, const std::vector<double>& floor,
                          double reach) {
  // Each line's box grown by the reach, and a coarse copy (every tenth point) with the
  // largest distance of a point from it: a grain farther than the reach plus that from the
  // coarse copy is out of reach, without measuring it against the whole line.
  constexpr std::size_t stride = 10;
  const std::size_t n = lines.size();
  std::vector<std::vector<Vector3d>> coarse(n);
  std::vector<double> slack(n, 0);
  std::vector<Eigen::AlignedBox3d> boxes(n);
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t i = 0; i < lines[k].size(); ++i) {
      boxes[k].extend(lines[k][i]);
      if (i % stride == 0 || i + 1 == lines[k].size())
        coarse[k].push_back(lines[k][i]);
    }
    for (const Vector3d& x : lines[k])
      slack[k] = std::max(slack[k], distance_to(coarse[k], x));
    boxes[k].min().array() -= reach;
    boxes[k].max().array() += reach;
  }
  LinesGrains out;
  out.removed.resize(n);
  out.kept.resize(n);
  for (std::size_t r = 0; r < grains.size(); ++r) {
    const Vector3d c = vec(grains.centroid[r]);
    if (!floor.empty() && c.z() > floor[r])
      continue;
    const bool removed = r < excavation.removal_frame.size() && excavation.removal_frame[r] >= 0;
    double nearest = std::numeric_limits<double>::infinity();
    std::size_t owner = n;
    for (std::size_t k = 0; k < n; ++k) {
      // Out of reach of line k, a grain is neither k's (a nearest line farther than the
      // reach does not count) nor around it.
      if (lines[k].empty() || !boxes[k].contains(c) || distance_to(coarse[k], c) - slack[k] > reach)
        continue;
      const double d = distance_to(lines[k], c);
      if (removed && d < nearest)
        nearest = d, owner = k;
      if (!removed && d <= reach) {
        out.kept[k].rows.push_back(r);
        out.kept[k].distances.push_back(d);
      }
    }
    if (owner < n && nearest <= reach) {
      out.removed[owner].rows.push_back(r);
      out.removed[owner].distances.push_back(nearest);
    }
  }
  return out;
}

// A tunnel of a track: its grains and centreline, before and after the fit.
struct Branch {
  std::vector<std::size_t> rows;
  std::vector<Vector3d> line;
  std::size_t track = 0;    // the track it was split from
  std::vector<Vec3> knots;  // fitted; empty: too few distinct places for a spline
};

// The refit needs the whole wall. The kept-grain weight of a whole table reads about 1 (0.8–1.9
// on the synthetic seeds, whose small tables make the estimate noisy, 3.4 on one), of one
// that keeps one kept grain in seven about 7.
constexpr double max_kept_grain_weight_for_wall_fit = 4;

// Each fitted centreline refitted as straight pieces against its walls
// (tunnel::fit_straight_walls). A removed grain belongs to the centreline nearest it (taking
// the detection's own assignment instead measured worse on the synthetic seeds), and grains in
// the surface layer take no part: clearing is no tunnel's.
void refit_straight_walls(std::vector<Branch>& branches, const GrainTable& grains,
                          const Excavation& excavation, const std::vector<double>& cut_height,
                          const TunnelParameters& p, const DugSpace& dug_space) {
  WallFitSettings settings;
  settings.tolerance = p.wall_fit_tolerance_mm * 1e-3;
  settings.stiffness = p.wall_fit_stiffness;
  settings.margin = p.wall_margin_mm * 1e-3;
  settings.kept_weight = kept_grain_weight(p.kept_grain_weight, dug_space);
  settings.diameter = p.cross_section_half_width_mm * 1e-3;
  settings.knot_spacing = p.wall_fit_knot_spacing_mm * 1e-3;
  // Grains this close to a first curve are offered to its fit, which takes those within its
  // starting wall radius and two diameters of its pieces.
  const double window = 6 * settings.diameter;
  std::vector<std::size_t> fitted;
  std::vector<std::vector<Vector3d>> lines;
  for (std::size_t k = 0; k < branches.size(); ++k)
    if (!branches[k].knots.empty()) {
      fitted.push_back(k);
      lines.push_back(curve_polyline(branches[k].knots));
    }
  const LinesGrains near = grains_around(lines, grains, excavation, cut_height, window);
  const auto centroids = [&](const GrainsAround& around) {
    std::vector<Vec3> out;
    for (const std::size_t r : around.rows)
      out.push_back(grains.centroid[r]);
    return out;
  };
  for (std::size_t k = 0; k < fitted.size(); ++k) {
    std::vector<Vec3>& knots = branches[fitted[k]].knots;
    WallFit fit =
        fit_straight_walls(knots, centroids(near.removed[k]), centroids(near.kept[k]), settings);
    if (!fit.knots.empty())
      knots = std::move(fit.knots);
  }
}

// The direction a polyline leaves its first point in, over `look` of it (or all of it);
// with reverse iterators, the opposite of the one it arrives at its last point in.
template <typename It>
Vector3d leaving_direction(It first, It last, double look) {
  double walked = 0;
  for (It k = std::next(first); k != last; ++k) {
    walked += (*k - *std::prev(k)).norm();
    if (walked >= look)
      return (*k - *first).normalized();
  }
  return (*std::prev(last) - *first).normalized();
}

// Where a tunnel meets another's front in the same frames, the clusters there hold both, go
// to one track, and the tunnel's next clusters go on from them: it goes on as a branch of
// that track, and its upper part is a centreline of its own track that ends before the
// meeting. A branch that starts on another centreline of its track (at a junction: the very
// point) is joined to the nearest centreline of another track that ends free (not at a
// junction) within `max_gap` of the branch's first point off the junction, arriving in a
// direction from which both the branch and the step to it turn less than the rules allow.
// `max_gap` is twice the track link: the upper part's last cluster was within it of the
// meeting, and so was the branch's first. The joined tunnel keeps the branch's track.
void join_across_tracks(std::vector<Branch>& branches, const CentrelineRules& rules,
                        double max_gap) {
  // Whether x is a point of another centreline of branch `self`'s track.
  const auto on_another = [&](std::size_t self, const Vector3d& x) {
    for (std::size_t k = 0; k < branches.size(); ++k)
      if (k != self && branches[k].track == branches[self].track &&
          std::find(branches[k].line.begin(), branches[k].line.end(), x) != branches[k].line.end())
        return true;
    return false;
  };
  const std::size_t n = branches.size();
  std::vector<char> from_junction(n, 0), free_end(n, 0);
  for (std::size_t k = 0; k < n; ++k)
    if (branches[k].line.size() >= 2) {
      from_junction[k] = on_another(k, branches[k].line.front());
      free_end[k] = !on_another(k, branches[k].line.back());
    }
  std::vector<char> joined(n, 0);
  for (std::size_t b = 0; b < n; ++b) {
    Branch& branch = branches[b];
    if (joined[b] || !from_junction[b])
      continue;
    const Vector3d leaving = leaving_direction(branch.line.begin(), branch.line.end(), rules.look);
    std::size_t upper = n;
    double nearest = max_gap;
    for (std::size_t u = 0; u < n; ++u) {
      const std::vector<Vector3d>& line = branches[u].line;
      if (u == b || joined[u] || !free_end[u] || branches[u].track == branch.track)
        continue;
      const Vector3d arriving = -leaving_direction(line.rbegin(), line.rend(), rules.look);
      const Vector3d bridge = branch.line[1] - line.back();
      const double gap = bridge.norm();
      if (gap <= nearest && arriving.dot(leaving) >= rules.max_turn_cos &&
          arriving.dot(bridge / gap) >= rules.max_turn_cos)
        nearest = gap, upper = u;
    }
    if (upper == n)
      continue;
    std::vector<Vector3d> line = branches[upper].line;
    line.insert(line.end(), branch.line.begin(), branch.line.end());
    branch.line = std::move(line);
    branch.rows.insert(branch.rows.end(), branches[upper].rows.begin(), branches[upper].rows.end());
    std::sort(branch.rows.begin(), branch.rows.end());
    branch.rows.erase(std::unique(branch.rows.begin(), branch.rows.end()), branch.rows.end());
    joined[upper] = 1;
  }
  std::vector<Branch> kept;
  for (std::size_t k = 0; k < n; ++k)
    if (!joined[k])
      kept.push_back(std::move(branches[k]));
  branches = std::move(kept);
}

}  // namespace

std::vector<Tunnel> detect_tunnels(const GrainTable& grains, const Excavation& excavation,
                                   const TunnelParameters& p, DetectionReport* report) {
  if (excavation.removal_frame.size() != grains.size())
    throw ParameterError("tunnels: " + std::to_string(excavation.removal_frame.size()) +
                         " removal frames for " + std::to_string(grains.size()) +
                         " grains; run burrow-cli track or import removal data first");
  // Built first: it refuses a non-finite centroid, naming the grain, before any grid sees it.
  const DugSpace dug(grains, excavation);
  DetectionReport local;
  DetectionReport& rep = report != nullptr ? *report : local;
  rep = {};
  // Rows by removal frame, each frame's rows sorted by grain id (independent of row order).
  // The sand's initial surface: the highest centroid within the layer depth horizontally.
  const double layer = p.surface_layer_mm * 1e-3;
  // A table that holds only some of the kept grains (the authors' public data: one in
  // seven) leaves gaps in every wall, through which the pieces of the refit slide: on
  // synthetic demo seed 1 thinned so, it took the digging angle error from 3.5° to 5.1°
  // with any weight. Such tables keep their first fit.
  const bool refit =
      p.wall_fit_tolerance_mm > 0 && p.cross_section_half_width_mm > 0 &&
      kept_grain_weight(p.kept_grain_weight, dug) <= max_kept_grain_weight_for_wall_fit;
  // Per row: the layer's floor above it (a removed grain above it is clearing; a kept one
  // there stands beside the cleared layer, not a tunnel's wall: needed for the refit only).
  const std::vector<double> cut_height = layer_floors(grains, excavation, layer, refit);
  std::map<std::int32_t, std::vector<std::size_t>> by_frame;
  for (std::size_t r = 0; r < grains.size(); ++r) {
    if (excavation.removal_frame[r] < 0)
      continue;
    ++rep.removed_grains;
    if (!cut_height.empty() && grains.centroid[r][2] > cut_height[r]) {
      ++rep.surface_clearing;
      continue;
    }
    by_frame[excavation.removal_frame[r]].push_back(r);
  }
  for (auto& [frame, rows] : by_frame) {
    std::sort(rows.begin(), rows.end(),
              [&](std::size_t a, std::size_t b) { return grains.id[a] < grains.id[b]; });
  }
  struct Track {
    std::vector<std::size_t> rows;
    std::vector<Vec3> backbone;                 // its clusters' centres, in frame order
    std::vector<std::int32_t> frames;           // distinct frames in which it grew, ascending
    std::vector<std::int32_t> backbone_frames;  // the frame of each backbone point
    // Where its front is heading in `frame`: its last frame's centre moved on at the pace
    // and in the direction of its last two frames. None when one of those frames added
    // more than one cluster (a track that branches has no one heading).
    [[nodiscard]] std::optional<Vector3d> heading(std::int32_t frame) const {
      const auto centre_of = [&](std::int32_t f) -> std::optional<Vector3d> {
        std::optional<Vector3d> centre;
        for (std::size_t k = 0; k < backbone.size(); ++k)
          if (backbone_frames[k] == f) {
            if (centre)
              return std::nullopt;
            centre = vec(backbone[k]);
          }
        return centre;
      };
      const std::optional<Vector3d> last = centre_of(frames.back());
      if (!last || frames.size() < 2)
        return last;
      const std::int32_t before = frames[frames.size() - 2];
      const std::optional<Vector3d> previous = centre_of(before);
      if (!previous)
        return std::nullopt;
      const Vector3d pace = (*last - *previous) / double(frames.back() - before);
      return *last + pace * double(frame - frames.back());
    }
    // Its front: grains removed in its last `window` active frames.
    [[nodiscard]] std::int32_t front_since(std::int64_t window) const {
      const auto n = static_cast<std::int64_t>(frames.size());
      return frames[static_cast<std::size_t>(
          std::max<std::int64_t>(0, n - std::max<std::int64_t>(1, window)))];
    }
  };
  const double track_link = p.track_link_mm * 1e-3;
  const double cluster_link = p.cluster_link_mm * 1e-3;
  std::vector<Track> tracks;
  std::vector<std::size_t> track_of(grains.size(), 0);  // the track each tracked row is in
  // The first frame of a track's front (every frame when front_frames is 0).
  const auto front_start = [&](const Track& track) {
    return p.front_frames > 0 ? track.front_since(p.front_frames)
                              : std::numeric_limits<std::int32_t>::min();
  };
  for (const auto& frame_rows : by_frame) {
    const std::int32_t frame = frame_rows.first;
    const auto& rows = frame_rows.second;
    // The tracks' fronts as they stand before this frame (its clusters only narrow them).
    PointGrid tracked(track_link);
    for (const Track& track : tracks) {
      const std::int32_t since = front_start(track);
      for (const std::size_t r : track.rows)
        if (excavation.removal_frame[r] >= since)
          tracked.insert(r, vec(grains.centroid[r]));
    }
    const std::vector<Cluster> clusters = cluster_frame(rows, grains, dug, cluster_link);
    rep.clusters += clusters.size();
    // The tracks with a front grain (one of its last front_frames active frames, removed
    // before this frame) within the track link of x, ascending, each with the distance of
    // the nearest. Only the front continues a tunnel: a new tunnel may start near an old
    // one's mouth without joining it (ants dig tunnels side by side from the surface). And
    // only its earlier frames: a cluster of this frame is apart from the others by
    // construction, so one that is near only them is a tunnel dug beside them.
    const auto fronts_near = [&](const Vector3d& x) {
      std::vector<std::pair<std::size_t, double>> near;
      tracked.near(x, [&](std::size_t q_row, const Vector3d& q) {
        const std::size_t t = track_of[q_row];
        const std::int32_t f = excavation.removal_frame[q_row];
        const double d = (q - x).norm();
        if (d > track_link || f >= frame || f < front_start(tracks[t]))
          return;
        const auto it = std::find_if(near.begin(), near.end(),
                                     [t](const auto& entry) { return entry.first == t; });
        if (it == near.end())
          near.emplace_back(t, d);
        else
          it->second = std::min(it->second, d);
      });
      std::sort(near.begin(), near.end());
      return near;
    };
    for (const Cluster& c : clusters) {
      // Tunnels that cross or pass within a link of each other in one frame leave one group
      // (demo seed 6: three tunnels in one group of 22 grains for three frames). Each grain
      // votes for the heading nearest it among the tracks whose front is within the link;
      // when two or more tracks win two votes or more, the cluster is split among them by
      // k-means seeded at their headings (ants dig straight on, so where the fronts pass
      // through each other the headings tell them apart).
      std::map<std::size_t, std::size_t> votes;
      std::map<std::size_t, std::optional<Vector3d>> headings;
      for (const std::size_t r : c.rows) {
        const Vector3d x = vec(grains.centroid[r]);
        std::size_t vote = tracks.size();
        double nearest = std::numeric_limits<double>::infinity();
        for (const auto& [t, distance] : fronts_near(x)) {
          auto [it, added] = headings.try_emplace(t);
          if (added)
            it->second = tracks[t].heading(frame);
          if (it->second && (*it->second - x).norm() < nearest)
            nearest = (*it->second - x).norm(), vote = t;
        }
        if (vote < tracks.size())
          ++votes[vote];
      }
      std::vector<std::size_t> claimants;
      for (const auto& [t, count] : votes)
        if (count >= 2)
          claimants.push_back(t);
      std::vector<std::pair<std::size_t, Cluster>> parts;
      if (claimants.size() >= 2) {
        std::vector<Vector3d> centres;
        for (const std::size_t t : claimants)
          centres.push_back(*headings.at(t));
        const std::vector<std::size_t> assignment = lloyd(c.rows, grains, centres);
        std::vector<Cluster> split(claimants.size());
        for (std::size_t i = 0; i < c.rows.size(); ++i)
          split[assignment[i]].rows.push_back(c.rows[i]);
        if (std::all_of(split.begin(), split.end(),
                        [](const Cluster& part) { return part.rows.size() >= 2; }))
          for (std::size_t k = 0; k < split.size(); ++k) {
            split[k].centre = centres[k];
            parts.emplace_back(claimants[k], std::move(split[k]));
          }
      }
      if (parts.empty()) {
        // The track with the front nearest the cluster's centre, or a new one.
        std::size_t best = tracks.size();
        double nearest = std::numeric_limits<double>::infinity();
        for (const auto& [t, distance] : fronts_near(c.centre))
          if (distance < nearest)
            nearest = distance, best = t;
        parts.emplace_back(best, c);
      }
      for (auto& [best, part] : parts) {
        if (best == tracks.size())
          tracks.emplace_back();
        Track& track = tracks[best];
        for (const std::size_t r : part.rows) {
          track.rows.push_back(r);
          track_of[r] = best;
        }
        track.backbone.push_back(vec3(part.centre));
        track.backbone_frames.push_back(frame);
        if (track.frames.empty() || track.frames.back() != frame)
          track.frames.push_back(frame);
      }
    }
  }
  const double spacing = p.knot_spacing_mm * 1e-3;
  const auto min_rows = static_cast<std::size_t>(std::max<std::int64_t>(p.min_grains, 4));
  const CentrelineRules rules = centreline_rules(p);
  std::vector<Branch> branches;
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    Track& track = tracks[t];
    if (track.rows.size() < min_rows) {
      rep.unassigned += track.rows.size();
      continue;
    }
    std::vector<std::vector<Vector3d>> lines;
    for (const std::vector<Vec3>& line : tree_centrelines(track.backbone, rules)) {
      lines.emplace_back();
      for (const Vec3& x : line)
        lines.back().push_back(vec(x));
    }
    if (lines.size() == 1) {
      branches.push_back({track.rows, lines[0], t, {}});
      continue;
    }
    std::vector<Branch> split(lines.size());
    for (std::size_t k = 0; k < lines.size(); ++k)
      split[k].line = lines[k], split[k].track = t;
    assign_to_nearest(track.rows, grains, split);
    for (Branch& b : split)
      if (b.rows.size() >= min_rows)
        branches.push_back(std::move(b));
  }
  join_across_tracks(branches, rules, 2 * track_link);
  for (Branch& b : branches)
    b.knots = fit_centreline(b.rows, b.line, grains, cut_height, spacing, p.smoothing);
  // Branches split from one track: each grain goes to the fitted centreline nearest it and
  // the branches are fitted again, twice. The spines run through the middle of a shared
  // upper part (two tunnels dug from nearby mouths), which drags both tunnels' tops toward
  // each other; the fitted curves separate them.
  for (int round = 0; round < 2; ++round) {
    for (std::size_t first = 0; first < branches.size();) {
      std::size_t last = first;
      while (last < branches.size() && branches[last].track == branches[first].track)
        ++last;
      if (last - first > 1) {
        std::vector<std::size_t> rows;
        std::vector<Branch> group;
        for (std::size_t k = first; k < last; ++k) {
          rows.insert(rows.end(), branches[k].rows.begin(), branches[k].rows.end());
          Branch g;
          g.track = branches[k].track;
          g.line = branches[k].knots.empty() ? branches[k].line : curve_polyline(branches[k].knots);
          group.push_back(std::move(g));
        }
        std::sort(rows.begin(), rows.end());
        rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
        assign_to_nearest(rows, grains, group);
        for (std::size_t k = first; k < last; ++k) {
          Branch& g = group[k - first];
          if (g.rows.size() < min_rows)
            continue;  // keep the previous fit rather than lose the tunnel
          std::vector<Vec3> knots =
              fit_centreline(g.rows, g.line, grains, cut_height, spacing, p.smoothing);
          if (knots.empty())
            continue;
          branches[k].rows = std::move(g.rows);
          branches[k].line = std::move(g.line);
          branches[k].knots = std::move(knots);
        }
      }
      first = last;
    }
  }
  if (refit)
    refit_straight_walls(branches, grains, excavation, cut_height, p, dug);
  std::vector<Tunnel> tunnels;
  for (Branch& b : branches) {
    if (b.knots.empty())
      continue;
    Tunnel tunnel;
    tunnel.id = static_cast<std::int32_t>(tunnels.size() + 1);
    tunnel.knots = std::move(b.knots);
    derive_in(tunnel, grains, excavation, p, dug);
    tunnels.push_back(std::move(tunnel));
  }
  return tunnels;
}

std::vector<double> tube_radii(std::span<const Tunnel> tunnels, const GrainTable& grains,
                               const Excavation& excavation, const TunnelParameters& p) {
  std::vector<double> radii(tunnels.size(), 0);
  if (tunnels.empty() || grains.size() == 0)
    return radii;
  const DugSpace dug(grains, excavation);
  const double weight = kept_grain_weight(p.kept_grain_weight, dug);
  const std::vector<double> floor =
      layer_floors(grains, excavation, p.surface_layer_mm * 1e-3, true);
  std::vector<std::vector<Vector3d>> lines(tunnels.size());
  for (std::size_t k = 0; k < tunnels.size(); ++k)
    for (const TunnelSample& s : tunnels[k].samples)
      lines[k].push_back(vec(s.position));
  const LinesGrains near =
      grains_around(lines, grains, excavation, floor, 4 * p.cross_section_half_width_mm * 1e-3);
  for (std::size_t k = 0; k < tunnels.size(); ++k)
    radii[k] = wall_radius(near.removed[k].distances, near.kept[k].distances,
                           p.wall_margin_mm * 1e-3, weight);
  return radii;
}

}  // namespace burrow::tunnel
