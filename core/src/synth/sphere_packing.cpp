#include "burrow/synth/sphere_packing.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace burrow::synth {

double frustum_radius(const Container& c, double z) {
  return c.bottom_radius + (c.top_radius - c.bottom_radius) * z / c.height;
}

double frustum_volume(const Container& c, double h) {
  const double r0 = c.bottom_radius, r1 = frustum_radius(c, h);
  return std::numbers::pi * h / 3.0 * (r0 * r0 + r0 * r1 + r1 * r1);
}

namespace {

// A uniform grid of cells over the packing's bounding box; `start`/`items` are a
// counting-sort layout (no allocation per iteration once sized).
struct CellGrid {
  Vec3 origin{};
  double cell = 1;
  std::array<int, 3> n{1, 1, 1};
  std::vector<int> start, items, cell_of;

  void build(const std::vector<Vec3>& x) {
    const std::size_t cells = static_cast<std::size_t>(n[0]) * n[1] * n[2];
    start.assign(cells + 1, 0);
    cell_of.resize(x.size());
    items.resize(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      std::array<int, 3> c{};
      for (int d = 0; d < 3; ++d) {
        c[d] = std::clamp(static_cast<int>((x[i][d] - origin[d]) / cell), 0, n[d] - 1);
      }
      cell_of[i] = (c[2] * n[1] + c[1]) * n[0] + c[0];
      ++start[static_cast<std::size_t>(cell_of[i]) + 1];
    }
    for (std::size_t k = 0; k < cells; ++k)
      start[k + 1] += start[k];
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < x.size(); ++i) {
      items[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[i])]++)] =
          static_cast<int>(i);
    }
  }
};

}  // namespace

PackingResult pack_spheres(const Container& c, double fill_height, std::vector<double> radii,
                           std::uint64_t seed, Progress progress, double tolerance,
                           int iterations) {
  const std::size_t n = radii.size();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double r_max = *std::max_element(radii.begin(), radii.end());
  const double z0 = c.axis_center[2];
  const double tan_beta = (c.top_radius - c.bottom_radius) / c.height;
  const double cos_beta = 1.0 / std::sqrt(1.0 + tan_beta * tan_beta);

  PackingResult result;
  result.centers.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = radii[i];
    for (;;) {
      const double z = r + unit(rng) * (fill_height - 2 * r);
      const double R = frustum_radius(c, z) - r;
      const double x = (2 * unit(rng) - 1) * R, y = (2 * unit(rng) - 1) * R;
      if (x * x + y * y <= R * R) {
        result.centers[i] = {c.axis_center[0] + x, c.axis_center[1] + y, z0 + z};
        break;
      }
    }
  }

  CellGrid grid;
  grid.cell = 2 * r_max;
  const double extent = c.top_radius + r_max;
  grid.origin = {c.axis_center[0] - extent, c.axis_center[1] - extent, z0 - r_max};
  grid.n = {static_cast<int>(std::ceil(2 * extent / grid.cell)) + 1,
            static_cast<int>(std::ceil(2 * extent / grid.cell)) + 1,
            static_cast<int>(std::ceil((fill_height + 2 * r_max) / grid.cell)) + 1};

  std::vector<Vec3> shift(n);
  std::vector<double> r(n);
  const int growth_iterations = static_cast<int>(0.6 * iterations);
  double shrink = 1.0;
  int it = 0;
  double max_overlap = 0;
  progress.begin_step("packing grains");
  for (; it < iterations * 3; ++it) {
    if (it % 16 == 0) {
      progress.check_cancelled();
      progress.update(std::min(1.0, double(it) / iterations));
    }
    const double growth = it < growth_iterations ? 0.5 + 0.5 * double(it) / growth_iterations : 1.0;
    for (std::size_t i = 0; i < n; ++i)
      r[i] = radii[i] * growth * shrink;
    grid.build(result.centers);
    std::fill(shift.begin(), shift.end(), Vec3{0, 0, 0});
    max_overlap = 0;
    const auto& x = result.centers;
    for (std::size_t i = 0; i < n; ++i) {
      const int ci = grid.cell_of[i];
      const int cx = ci % grid.n[0], cy = (ci / grid.n[0]) % grid.n[1],
                cz = ci / (grid.n[0] * grid.n[1]);
      for (int dz = -1; dz <= 1; ++dz) {
        const int z = cz + dz;
        if (z < 0 || z >= grid.n[2])
          continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const int y = cy + dy;
          if (y < 0 || y >= grid.n[1])
            continue;
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = cx + dx;
            if (xx < 0 || xx >= grid.n[0])
              continue;
            const auto cell = static_cast<std::size_t>((z * grid.n[1] + y) * grid.n[0] + xx);
            for (int k = grid.start[cell]; k < grid.start[cell + 1]; ++k) {
              const auto j = static_cast<std::size_t>(grid.items[static_cast<std::size_t>(k)]);
              if (j <= i)
                continue;
              const double ex = x[i][0] - x[j][0], ey = x[i][1] - x[j][1], ez = x[i][2] - x[j][2];
              const double d2 = ex * ex + ey * ey + ez * ez;
              const double reach = r[i] + r[j];
              if (d2 >= reach * reach)
                continue;
              const double d = std::sqrt(std::max(d2, 1e-30));
              const double overlap = reach - d;
              max_overlap = std::max(max_overlap, overlap / std::min(r[i], r[j]));
              // Each moves half the overlap, the smaller grain a little more.
              const double wi = r[j] / reach, wj = r[i] / reach;
              const double s = overlap / d;
              shift[i] = {shift[i][0] + ex * s * wi, shift[i][1] + ey * s * wi,
                          shift[i][2] + ez * s * wi};
              shift[j] = {shift[j][0] - ex * s * wj, shift[j][1] - ey * s * wj,
                          shift[j][2] - ez * s * wj};
            }
          }
        }
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      Vec3& p = result.centers[i];
      for (int d = 0; d < 3; ++d)
        p[d] += shift[i][d];
      // Walls: floor, the lid at the fill height, the conical side.
      double z = p[2] - z0;
      if (z < r[i]) {
        max_overlap = std::max(max_overlap, (r[i] - z) / r[i]);
        p[2] = z0 + r[i];
      }
      if (z > fill_height - r[i]) {
        max_overlap = std::max(max_overlap, (z - fill_height + r[i]) / r[i]);
        p[2] = z0 + fill_height - r[i];
      }
      z = p[2] - z0;
      const double rx = p[0] - c.axis_center[0], ry = p[1] - c.axis_center[1];
      const double rho = std::sqrt(rx * rx + ry * ry);
      const double allowed = frustum_radius(c, z) - r[i] / cos_beta;
      if (rho > allowed && rho > 0) {
        max_overlap = std::max(max_overlap, (rho - allowed) * cos_beta / r[i]);
        const double scale = allowed / rho;
        p[0] = c.axis_center[0] + rx * scale;
        p[1] = c.axis_center[1] + ry * scale;
      }
    }
    if (it >= growth_iterations && max_overlap < tolerance) {
      break;
    }
    if (it >= iterations && (it - iterations) % 100 == 99) {
      shrink *= 0.99;  // jammed: give the packing room
    }
  }
  result.radii.resize(n);
  double solid = 0;
  for (std::size_t i = 0; i < n; ++i) {
    result.radii[i] = radii[i] * shrink;
    solid += 4.0 / 3.0 * std::numbers::pi * std::pow(result.radii[i], 3);
  }
  result.solid_fraction = solid / frustum_volume(c, fill_height);
  result.max_overlap = max_overlap;
  result.iterations = it;
  progress.update(1.0);
  return result;
}

}  // namespace burrow::synth
