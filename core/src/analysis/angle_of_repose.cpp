#include "burrow/analysis/angle_of_repose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "burrow/error.h"

namespace burrow::analysis {

namespace {

// 1.5 × the median nearest-neighbour distance, over at most 2000 evenly strided centroids
// (each against all): enough for a slab width, linear in the pile's size.
double default_slab_half_width(std::span<const Vec3> c) {
  const std::size_t stride = std::max<std::size_t>(1, c.size() / 2000);
  std::vector<double> nearest;
  for (std::size_t i = 0; i < c.size(); i += stride) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < c.size(); ++j) {
      if (j != i) {
        const double dx = c[j][0] - c[i][0], dy = c[j][1] - c[i][1], dz = c[j][2] - c[i][2];
        best = std::min(best, dx * dx + dy * dy + dz * dz);
      }
    }
    nearest.push_back(std::sqrt(best));
  }
  std::nth_element(nearest.begin(),
                   nearest.begin() + static_cast<std::ptrdiff_t>(nearest.size() / 2),
                   nearest.end());
  return 1.5 * nearest[nearest.size() / 2];
}

}  // namespace

ReposeSection repose_section(std::span<const Vec3> centroids, const ReposeMeasurement& frame,
                             double azimuth_rad, const ReposeOptions& options) {
  ReposeSection section;
  section.azimuth_rad = azimuth_rad;
  const double ex = std::cos(azimuth_rad), ey = std::sin(azimuth_rad);
  for (const Vec3& p : centroids) {
    const double dx = p[0] - frame.axis_xy[0], dy = p[1] - frame.axis_xy[1];
    if (std::abs(-ey * dx + ex * dy) <= frame.slab_half_width_m) {
      section.points.push_back({ex * dx + ey * dy, p[2]});
    }
  }
  section.hull = tunnel::convex_hull(section.points);
  const double height = frame.top_z - frame.base_z;
  const double z_low = frame.base_z + options.lower_fraction * height;
  const double z_high = frame.base_z + options.upper_fraction * height;

  // Points every ~1/200 of the perimeter along the hull's upper boundary (edges whose
  // outward normal points up), inside the height band; the flank is their side of s = 0.
  const std::size_t n = section.hull.size();
  double perimeter = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& a = section.hull[k];
    const auto& b = section.hull[(k + 1) % n];
    perimeter += std::hypot(b[0] - a[0], b[1] - a[1]);
  }
  std::array<double, 2> sum_s{}, sum_z{}, sum_ss{}, sum_sz{};
  if (n >= 3 && perimeter > 0) {
    const double spacing = perimeter / 200;
    for (std::size_t k = 0; k < n; ++k) {
      const auto& a = section.hull[k];
      const auto& b = section.hull[(k + 1) % n];
      const double ds = b[0] - a[0], dz = b[1] - a[1];
      const double edge = std::hypot(ds, dz);
      // Counter-clockwise hull: the outward normal of edge (ds, dz) is (dz, −ds).
      if (edge <= 0 || -ds <= 0) {
        continue;
      }
      const auto samples = static_cast<int>(std::ceil(edge / spacing));
      for (int m = 0; m < samples; ++m) {
        const double w = (m + 0.5) / samples;
        const double s = a[0] + w * ds, z = a[1] + w * dz;
        if (z < z_low || z > z_high) {
          continue;
        }
        const int side = s < 0 ? 0 : 1;
        sum_s[side] += s;
        sum_z[side] += z;
        sum_ss[side] += s * s;
        sum_sz[side] += s * z;
        ++section.fitted_points[side];
      }
    }
  }
  for (int side = 0; side < 2; ++side) {
    const auto m = static_cast<double>(section.fitted_points[side]);
    const double denominator = m * sum_ss[side] - sum_s[side] * sum_s[side];
    if (section.fitted_points[side] < 3 || !(std::abs(denominator) > 0)) {
      section.angle_rad[side] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    section.slope[side] = (m * sum_sz[side] - sum_s[side] * sum_z[side]) / denominator;
    section.intercept[side] = (sum_z[side] - section.slope[side] * sum_s[side]) / m;
    section.angle_rad[side] = std::atan(std::abs(section.slope[side]));
  }
  return section;
}

ReposeMeasurement measure_angle_of_repose(std::span<const Vec3> centroids,
                                          const ReposeOptions& options) {
  if (centroids.size() < 10) {
    throw ParameterError("angle of repose: " + std::to_string(centroids.size()) +
                         " grains; expected a pile of at least 10");
  }
  if (options.sections < 1 || !(options.lower_fraction >= 0) || !(options.upper_fraction <= 1) ||
      !(options.lower_fraction < options.upper_fraction) || !(options.slab_half_width_m >= 0) ||
      !std::isfinite(options.slab_half_width_m)) {
    throw ParameterError("angle of repose: sections " + std::to_string(options.sections) +
                         ", height band " + std::to_string(options.lower_fraction) + "–" +
                         std::to_string(options.upper_fraction) + ", slab " +
                         std::to_string(options.slab_half_width_m) +
                         " m; expected sections ≥ 1, 0 ≤ lower < upper ≤ 1 and a slab ≥ 0");
  }
  ReposeMeasurement out;
  double mx = 0, my = 0;
  out.base_z = std::numeric_limits<double>::infinity();
  out.top_z = -out.base_z;
  for (const Vec3& p : centroids) {
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      throw ParameterError("angle of repose: a centroid is not finite; expected positions in m");
    }
    mx += p[0];
    my += p[1];
    out.base_z = std::min(out.base_z, p[2]);
    out.top_z = std::max(out.top_z, p[2]);
  }
  const auto n = static_cast<double>(centroids.size());
  out.axis_xy = options.axis_xy.value_or(std::array<double, 2>{mx / n, my / n});
  out.slab_half_width_m = options.slab_half_width_m > 0 ? options.slab_half_width_m
                                                        : default_slab_half_width(centroids);
  double sum = 0, sum_sq = 0;
  for (int k = 0; k < options.sections; ++k) {
    ReposeSection section =
        repose_section(centroids, out, std::numbers::pi * k / options.sections, options);
    for (const double angle : section.angle_rad) {
      if (std::isfinite(angle)) {
        sum += angle;
        sum_sq += angle * angle;
        ++out.flanks;
      }
    }
    out.sections.push_back(std::move(section));
  }
  if (out.flanks > 0) {
    const auto f = static_cast<double>(out.flanks);
    out.mean_angle_rad = sum / f;
    out.std_angle_rad =
        out.flanks > 1 ? std::sqrt(std::max(0.0, (sum_sq - sum * sum / f) / (f - 1))) : 0.0;
  } else {
    out.mean_angle_rad = std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

}  // namespace burrow::analysis
