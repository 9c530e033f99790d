#include "burrow/tunnel/statistics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "burrow/tunnel/tunnels.h"

namespace burrow::tunnel {

Distribution distribution(std::vector<double> values) {
  Distribution d;
  std::erase_if(values, [](double v) { return !std::isfinite(v); });
  d.count = values.size();
  if (values.empty())
    return d;
  std::sort(values.begin(), values.end());
  double sum = 0;
  for (const double v : values)
    sum += v;
  d.mean = sum / double(values.size());
  // Linear interpolation between order statistics (NumPy's default percentile).
  const auto quantile = [&](double q) {
    const double at = q * double(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(at));
    const std::size_t hi = std::min(values.size() - 1, lo + 1);
    return values[lo] + (at - double(lo)) * (values[hi] - values[lo]);
  };
  d.p10 = quantile(0.1);
  d.median = quantile(0.5);
  d.p90 = quantile(0.9);
  return d;
}

TunnelStatistics tunnel_statistics(const Project& project) {
  return tunnel_statistics(project.tunnels, project.grains, project.excavation,
                           project.parameters.tunnel);
}

TunnelStatistics tunnel_statistics(const std::vector<Tunnel>& tunnels, const GrainTable& g,
                                   const Excavation& e, const TunnelParameters& parameters) {
  TunnelStatistics out;
  std::vector<double> removed_volumes, kept_volumes;
  for (std::size_t r = 0; r < g.size(); ++r) {
    const bool removed = r < e.removal_frame.size() && e.removal_frame[r] >= 0;
    (removed ? out.removed : out.kept) += 1;
    (removed ? removed_volumes : kept_volumes).push_back(g.volume[r]);
  }
  out.volumes_known =
      g.size() > 0 && std::all_of(g.volume.begin(), g.volume.end(), [](double v) { return v > 0; });
  if (out.volumes_known && !removed_volumes.empty() && !kept_volumes.empty()) {
    out.volume_ks = ks_two_sample(removed_volumes, kept_volumes);
    out.median_removed_volume = distribution(removed_volumes).median;
    out.median_kept_volume = distribution(kept_volumes).median;
  }
  const double reach = 4 * parameters.cross_section_half_width_mm * 1e-3;
  std::vector<double> all_angles, all_radii, all_moments, all_walls, all_tubes;
  const std::vector<double> tubes = tube_radii(tunnels, g, e, parameters);
  for (const Tunnel& t : tunnels) {
    TunnelSummary s;
    s.id = t.id;
    s.length = t.samples.empty() ? 0 : t.samples.back().arc_length;
    std::vector<double> angles, radii, moments, walls;
    for (const TunnelSample& p : t.samples) {
      angles.push_back(p.digging_angle);
      if (p.radius > 0)
        radii.push_back(p.radius);
      if (p.moment_radius > 0)
        moments.push_back(p.moment_radius);
      if (p.wall_radius > 0)
        walls.push_back(p.wall_radius);
    }
    // Grains outside the samples' bounding box grown by the reach cannot be near any.
    Eigen::AlignedBox3d box;
    for (const TunnelSample& p : t.samples)
      box.extend(Eigen::Vector3d(p.position[0], p.position[1], p.position[2]));
    box.min().array() -= reach;
    box.max().array() += reach;
    for (std::size_t r = 0; r < g.size(); ++r) {
      if (!(r < e.removal_frame.size() && e.removal_frame[r] >= 0))
        continue;
      const Eigen::Vector3d c(g.centroid[r][0], g.centroid[r][1], g.centroid[r][2]);
      if (!box.contains(c))
        continue;
      const bool near = std::any_of(t.samples.begin(), t.samples.end(), [&](const TunnelSample& p) {
        return (Eigen::Vector3d(p.position[0], p.position[1], p.position[2]) - c).norm() <= reach;
      });
      if (near) {
        ++s.removed_grains;
        s.removed_volume += g.volume[r];
      }
    }
    for (const TunnelSegment& seg : t.segments)
      s.segment_angles.push_back(seg.digging_angle);
    all_angles.insert(all_angles.end(), angles.begin(), angles.end());
    all_radii.insert(all_radii.end(), radii.begin(), radii.end());
    all_moments.insert(all_moments.end(), moments.begin(), moments.end());
    all_walls.insert(all_walls.end(), walls.begin(), walls.end());
    s.digging_angle = distribution(std::move(angles));
    s.radius = distribution(std::move(radii));
    s.moment_radius = distribution(std::move(moments));
    s.wall_radius = distribution(std::move(walls));
    s.tube_radius = tubes[out.tunnels.size()];
    if (s.tube_radius > 0)
      all_tubes.push_back(s.tube_radius);
    out.tunnels.push_back(std::move(s));
  }
  out.digging_angle = distribution(std::move(all_angles));
  out.radius = distribution(std::move(all_radii));
  out.moment_radius = distribution(std::move(all_moments));
  out.wall_radius = distribution(std::move(all_walls));
  out.tube_radius = distribution(std::move(all_tubes));
  return out;
}

}  // namespace burrow::tunnel
