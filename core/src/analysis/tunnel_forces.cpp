#include "burrow/analysis/tunnel_forces.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

namespace burrow::analysis {

double TunnelForceFrame::ratio() const {
  if (surface_grains == 0 || far_grains == 0 || !(far_mean_force > 0))
    return std::numeric_limits<double>::quiet_NaN();
  return surface_mean_force / far_mean_force;
}

namespace {

/// Excavated centroids in a uniform grid of cells `cell` wide, for nearest-distance queries.
class PointGrid {
 public:
  PointGrid(const std::vector<Vec3>& points, double cell) : cell_(cell), points_(points) {
    for (std::uint32_t i = 0; i < points.size(); ++i)
      cells_[key(points[i])].push_back(i);
  }
  /// Distance to the nearest point, or +inf when none lies within `reach` (≤ cell).
  [[nodiscard]] double nearest(const Vec3& x, double reach) const {
    double best2 = reach * reach;
    bool found = false;
    const auto c = coords(x);
    for (std::int64_t dz = -1; dz <= 1; ++dz)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(pack(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it == cells_.end())
            continue;
          for (std::uint32_t i : it->second) {
            const Vec3& p = points_[i];
            const double d2 = (p[0] - x[0]) * (p[0] - x[0]) + (p[1] - x[1]) * (p[1] - x[1]) +
                              (p[2] - x[2]) * (p[2] - x[2]);
            if (d2 <= best2) {
              best2 = d2;
              found = true;
            }
          }
        }
    return found ? std::sqrt(best2) : std::numeric_limits<double>::infinity();
  }

 private:
  [[nodiscard]] std::array<std::int64_t, 3> coords(const Vec3& x) const {
    return {static_cast<std::int64_t>(std::floor(x[0] / cell_)),
            static_cast<std::int64_t>(std::floor(x[1] / cell_)),
            static_cast<std::int64_t>(std::floor(x[2] / cell_))};
  }
  static std::uint64_t pack(std::int64_t i, std::int64_t j, std::int64_t k) {
    const auto u = [](std::int64_t v) {
      return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFF;
    };
    return u(i) | (u(j) << 21) | (u(k) << 42);
  }
  [[nodiscard]] std::uint64_t key(const Vec3& x) const {
    const auto c = coords(x);
    return pack(c[0], c[1], c[2]);
  }
  double cell_;
  const std::vector<Vec3>& points_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace

std::vector<TunnelForceFrame> tunnel_forces(const Project& project, double surface_distance,
                                            double far_distance, double height_bin) {
  std::vector<TunnelForceFrame> out;
  const auto& removal = project.excavation.removal_frame;
  for (const SimulationFrame& frame : project.simulation_frames) {
    TunnelForceFrame r;
    r.frame_index = frame.frame_index;
    std::vector<Vec3> excavated;
    for (std::size_t row = 0; row < removal.size() && row < project.grains.size(); ++row)
      if (removal[row] != Excavation::never_removed && removal[row] <= frame.frame_index)
        excavated.push_back(project.grains.centroid[row]);
    r.removed_so_far = excavated.size();
    r.depth_matched_ratio = std::numeric_limits<double>::quiet_NaN();
    if (excavated.empty()) {
      out.push_back(r);
      continue;
    }
    std::unordered_map<std::uint32_t, std::size_t> slot;
    for (std::size_t k = 0; k < frame.grain_rows.size(); ++k)
      slot.emplace(frame.grain_rows[k], k);
    std::vector<double> load(frame.grain_rows.size(), 0);
    for (const ContactRecord& c : frame.contacts) {
      const double f =
          std::sqrt(c.force[0] * c.force[0] + c.force[1] * c.force[1] + c.force[2] * c.force[2]);
      if (auto it = slot.find(c.first); it != slot.end())
        load[it->second] += f;
      if (c.second != ContactRecord::wall_contact)
        if (auto it = slot.find(c.second); it != slot.end())
          load[it->second] += f;
    }
    const PointGrid grid(excavated, far_distance);
    double surface_sum = 0, far_sum = 0;
    std::vector<std::size_t> surface;
    std::map<std::int64_t, std::pair<double, std::size_t>> far_by_height;  // bin → Σ, count
    const auto bin = [&](const Vec3& x) {
      return static_cast<std::int64_t>(std::floor(x[2] / height_bin));
    };
    for (std::size_t k = 0; k < frame.grain_rows.size(); ++k) {
      const double d = grid.nearest(frame.position[k], far_distance);
      if (d <= surface_distance) {
        ++r.surface_grains;
        surface_sum += load[k];
        surface.push_back(k);
      } else if (!std::isfinite(d)) {
        ++r.far_grains;
        far_sum += load[k];
        auto& b = far_by_height[bin(frame.position[k])];
        b.first += load[k];
        ++b.second;
      }
    }
    double matched_surface = 0, matched_far = 0;
    for (std::size_t k : surface) {
      const auto it = far_by_height.find(bin(frame.position[k]));
      if (it == far_by_height.end())
        continue;
      ++r.depth_matched_grains;
      matched_surface += load[k];
      matched_far += it->second.first / static_cast<double>(it->second.second);
    }
    if (r.depth_matched_grains > 0) {
      r.depth_matched_far_force = matched_far / static_cast<double>(r.depth_matched_grains);
      if (matched_far > 0)
        r.depth_matched_ratio = matched_surface / matched_far;
    }
    if (r.surface_grains > 0)
      r.surface_mean_force = surface_sum / static_cast<double>(r.surface_grains);
    if (r.far_grains > 0)
      r.far_mean_force = far_sum / static_cast<double>(r.far_grains);
    out.push_back(r);
  }
  return out;
}

}  // namespace burrow::analysis
