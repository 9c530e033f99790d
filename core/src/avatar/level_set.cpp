#include "burrow/avatar/level_set.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

namespace burrow::avatar {

LevelSetSample sample(const LevelSetRef& grid, const Vec3& p) {
  LevelSetSample out;
  const std::int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  if (nx < 2 || ny < 2 || nz < 2)
    return out;
  std::array<double, 3> u{};
  std::array<std::int64_t, 3> i0{};
  const std::array<std::int64_t, 3> n{nx, ny, nz};
  for (int d = 0; d < 3; ++d) {
    u[d] = (p[d] - grid.origin[d]) / grid.spacing;
    if (!(u[d] >= 0 && u[d] <= double(n[d] - 1)))
      return out;  // also rejects NaN
    i0[d] = std::min<std::int64_t>(static_cast<std::int64_t>(u[d]), n[d] - 2);
    u[d] -= double(i0[d]);
  }
  const std::size_t base = static_cast<std::size_t>(i0[0] + nx * (i0[1] + ny * i0[2]));
  const std::size_t sx = 1, sy = static_cast<std::size_t>(nx),
                    sz = static_cast<std::size_t>(nx * ny);
  const float* f = grid.phi.data() + base;
  const double c000 = f[0], c100 = f[sx], c010 = f[sy], c110 = f[sx + sy];
  const double c001 = f[sz], c101 = f[sx + sz], c011 = f[sy + sz], c111 = f[sx + sy + sz];
  const double x = u[0], y = u[1], z = u[2];
  // Bilinear in (y, z) of the x-interpolated edges, and their derivatives.
  const double e00 = c000 + x * (c100 - c000), e10 = c010 + x * (c110 - c010);
  const double e01 = c001 + x * (c101 - c001), e11 = c011 + x * (c111 - c011);
  const double f0 = e00 + y * (e10 - e00), f1 = e01 + y * (e11 - e01);
  out.phi = f0 + z * (f1 - f0);
  const double dx00 = c100 - c000, dx10 = c110 - c010, dx01 = c101 - c001, dx11 = c111 - c011;
  const double dx0 = dx00 + y * (dx10 - dx00), dx1 = dx01 + y * (dx11 - dx01);
  const double dy0 = e10 - e00, dy1 = e11 - e01;
  out.gradient = {(dx0 + z * (dx1 - dx0)) / grid.spacing, (dy0 + z * (dy1 - dy0)) / grid.spacing,
                  (f1 - f0) / grid.spacing};
  out.inside = true;
  return out;
}

namespace {

struct Offset {
  int di, dj, dk;
};

// The 13 neighbours that precede a sample in raster order (z slowest); the other 13 are
// their negatives.
constexpr std::array<Offset, 13> preceding_neighbours() {
  std::array<Offset, 13> out{};
  int n = 0;
  for (int dk = -1; dk <= 1; ++dk)
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di)
        if (dk < 0 || (dk == 0 && (dj < 0 || (dj == 0 && di < 0))))
          out[n++] = {di, dj, dk};
  return out;
}
constexpr auto preceding = preceding_neighbours();

bool inside_solid(float phi) {
  return phi < 0;
}

}  // namespace

void reinitialise(LevelSetGrid& grid, std::vector<float>& scratch) {
  const std::int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  const std::size_t count = grid.phi.size();
  assert(static_cast<std::int64_t>(count) == nx * ny * nz);
  // Per sample: closest point (3), squared distance (1) and its refinement (1).
  scratch.assign(5 * count, 0.0f);
  float* cp = scratch.data();
  float* d2 = scratch.data() + 3 * count;
  float* refined = scratch.data() + 4 * count;
  constexpr float far = std::numeric_limits<float>::infinity();
  std::fill(d2, d2 + count, far);
  const float* phi = grid.phi.data();
  const std::int64_t sy = nx, sz = nx * ny;
  bool any_seed = false;
  for (std::int64_t k = 0; k < nz; ++k) {
    for (std::int64_t j = 0; j < ny; ++j) {
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::int64_t at = i + sy * j + sz * k;
        const float s = phi[at];
        const bool in = inside_solid(s);
        const std::int64_t ijk[3] = {i, j, k};
        const std::int64_t n[3] = {nx, ny, nz};
        const std::int64_t stride[3] = {1, sy, sz};
        double best = std::numeric_limits<double>::infinity();
        double best_point[3] = {0, 0, 0};
        double gradient[3] = {0, 0, 0};
        bool seed = false;
        for (int d = 0; d < 3; ++d) {
          const bool has_minus = ijk[d] > 0, has_plus = ijk[d] + 1 < n[d];
          const double minus = has_minus ? phi[at - stride[d]] : s;
          const double plus = has_plus ? phi[at + stride[d]] : s;
          const int span = (has_minus ? 1 : 0) + (has_plus ? 1 : 0);
          gradient[d] = span > 0 ? (plus - minus) / span : 0.0;
          for (int side = -1; side <= 1; side += 2) {
            if ((side < 0 && !has_minus) || (side > 0 && !has_plus))
              continue;
            const double other = side < 0 ? minus : plus;
            if (inside_solid(static_cast<float>(other)) == in)
              continue;
            seed = true;
            const double t = double(s) / (double(s) - other);  // in [0, 1]
            if (t < best) {
              best = t;
              best_point[0] = double(i);
              best_point[1] = double(j);
              best_point[2] = double(k);
              best_point[d] += side * t;
            }
          }
        }
        if (!seed)
          continue;
        any_seed = true;
        const double g2 =
            gradient[0] * gradient[0] + gradient[1] * gradient[1] + gradient[2] * gradient[2];
        if (g2 > 1e-20) {
          const double newton = std::abs(double(s)) / std::sqrt(g2);
          if (newton <= best) {  // the true distance never exceeds an edge crossing's
            const double step = double(s) / g2;
            best = newton;
            best_point[0] = double(i) - step * gradient[0];
            best_point[1] = double(j) - step * gradient[1];
            best_point[2] = double(k) - step * gradient[2];
          }
        }
        cp[3 * at] = static_cast<float>(best_point[0]);
        cp[3 * at + 1] = static_cast<float>(best_point[1]);
        cp[3 * at + 2] = static_cast<float>(best_point[2]);
        d2[at] = static_cast<float>(best * best);
      }
    }
  }
  if (!any_seed)
    return;

  // Closest-point propagation: a sample adopts a neighbour's closest point when that is
  // nearer than its own.
  auto relax = [&](std::int64_t i, std::int64_t j, std::int64_t k, int sign) {
    const std::int64_t at = i + sy * j + sz * k;
    float best = d2[at];
    std::int64_t from = -1;
    const float fi = float(i), fj = float(j), fk = float(k);
    for (const Offset& o : preceding) {
      const std::int64_t ni = i + sign * o.di, nj = j + sign * o.dj, nk = k + sign * o.dk;
      if (ni < 0 || nj < 0 || nk < 0 || ni >= nx || nj >= ny || nk >= nz)
        continue;
      const std::int64_t nb = ni + sy * nj + sz * nk;
      if (d2[nb] == far)
        continue;
      const float ex = fi - cp[3 * nb], ey = fj - cp[3 * nb + 1], ez = fk - cp[3 * nb + 2];
      const float candidate = ex * ex + ey * ey + ez * ez;
      if (candidate < best) {
        best = candidate;
        from = nb;
      }
    }
    if (from >= 0) {
      d2[at] = best;
      cp[3 * at] = cp[3 * from];
      cp[3 * at + 1] = cp[3 * from + 1];
      cp[3 * at + 2] = cp[3 * from + 2];
    }
  };
  for (std::int64_t k = 0; k < nz; ++k)
    for (std::int64_t j = 0; j < ny; ++j)
      for (std::int64_t i = 0; i < nx; ++i)
        relax(i, j, k, +1);
  for (std::int64_t k = nz - 1; k >= 0; --k)
    for (std::int64_t j = ny - 1; j >= 0; --j)
      for (std::int64_t i = nx - 1; i >= 0; --i)
        relax(i, j, k, -1);

  // Near the surface, where contacts are decided, refine each closest point: project the
  // sample onto the tangent plane at its closest point, pull that back onto the zero level
  // set of the interpolated input, and keep the result when it is nearer. This removes
  // the error of having only one surface point per seed (up to half a cell) and is exact
  // for planes.
  const LevelSetRef input{grid.dims, 1.0, {0, 0, 0}, grid.phi};  // cell coordinates
  // (4 cells)²: propagated distances overestimate, so this covers three cells.
  constexpr float band2 = 16.0f;
  auto on_surface = [&](Vec3& q) {
    for (int iteration = 0; iteration < 4; ++iteration) {
      const LevelSetSample f = sample(input, q);
      const double g2 = f.gradient[0] * f.gradient[0] + f.gradient[1] * f.gradient[1] +
                        f.gradient[2] * f.gradient[2];
      if (!f.inside || !(g2 > 1e-20))
        return false;
      if (std::abs(f.phi) <= 1e-5 * std::sqrt(g2))
        return true;
      for (int d = 0; d < 3; ++d)
        q[d] -= f.phi * f.gradient[d] / g2;
    }
    const LevelSetSample f = sample(input, q);
    const double g2 = f.gradient[0] * f.gradient[0] + f.gradient[1] * f.gradient[1] +
                      f.gradient[2] * f.gradient[2];
    return f.inside && std::abs(f.phi) <= 1e-3 * std::sqrt(g2);
  };
  std::copy(d2, d2 + count, refined);
  for (std::int64_t k = 0; k < nz; ++k) {
    for (std::int64_t j = 0; j < ny; ++j) {
      for (std::int64_t i = 0; i < nx; ++i) {
        const std::int64_t at = i + sy * j + sz * k;
        if (!(d2[at] <= band2))
          continue;
        const Vec3 x{double(i), double(j), double(k)};
        Vec3 p{cp[3 * at], cp[3 * at + 1], cp[3 * at + 2]};
        for (int iteration = 0; iteration < 2; ++iteration) {
          // A seed's Newton step may leave the grid; take the normal at the nearest point
          // inside it.
          const Vec3 inside{std::clamp(p[0], 0.0, double(nx - 1)),
                            std::clamp(p[1], 0.0, double(ny - 1)),
                            std::clamp(p[2], 0.0, double(nz - 1))};
          const LevelSetSample f = sample(input, inside);
          const double g = std::sqrt(f.gradient[0] * f.gradient[0] + f.gradient[1] * f.gradient[1] +
                                     f.gradient[2] * f.gradient[2]);
          if (!f.inside || !(g > 1e-10))
            break;
          const Vec3 n{f.gradient[0] / g, f.gradient[1] / g, f.gradient[2] / g};
          const double along = (x[0] - p[0]) * n[0] + (x[1] - p[1]) * n[1] + (x[2] - p[2]) * n[2];
          Vec3 q{x[0] - along * n[0], x[1] - along * n[1], x[2] - along * n[2]};
          if (!on_surface(q))
            break;
          const double e0 = x[0] - q[0], e1 = x[1] - q[1], e2 = x[2] - q[2];
          const auto candidate = static_cast<float>(e0 * e0 + e1 * e1 + e2 * e2);
          if (candidate < refined[at])
            refined[at] = candidate;
          p = q;
        }
      }
    }
  }

  const double h = grid.spacing;
  d2 = refined;
  for (std::size_t at = 0; at < count; ++at) {
    const double distance = std::sqrt(double(d2[at])) * h;
    grid.phi[at] = static_cast<float>(inside_solid(grid.phi[at]) ? -distance : distance);
  }
}

MassProperties integrate_mass_properties(const LevelSetRef& grid, double density,
                                         double heaviside_width) {
  assert(heaviside_width > 0);
  const std::int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  const double h = grid.spacing, eps = heaviside_width;
  // Coordinates relative to the grid centre keep the second moments free of cancellation.
  const Vec3 centre{grid.origin[0] + 0.5 * h * double(nx - 1),
                    grid.origin[1] + 0.5 * h * double(ny - 1),
                    grid.origin[2] + 0.5 * h * double(nz - 1)};
  double volume = 0, area = 0;
  double s[3] = {0, 0, 0};
  double m2[6] = {0, 0, 0, 0, 0, 0};  // Σ w x x, y y, z z, x y, x z, y z
  std::size_t at = 0;
  for (std::int64_t k = 0; k < nz; ++k) {
    const double z = grid.origin[2] + h * double(k) - centre[2];
    for (std::int64_t j = 0; j < ny; ++j) {
      const double y = grid.origin[1] + h * double(j) - centre[1];
      for (std::int64_t i = 0; i < nx; ++i, ++at) {
        const double phi = grid.phi[at];
        if (phi >= eps)
          continue;
        double w = 1;
        if (phi > -eps) {
          const double t = -phi / eps;
          w = 0.5 + 0.5 * t + std::sin(std::numbers::pi * t) / (2 * std::numbers::pi);
          area += (1 + std::cos(std::numbers::pi * t)) / (2 * eps);
        }
        const double x = grid.origin[0] + h * double(i) - centre[0];
        volume += w;
        s[0] += w * x;
        s[1] += w * y;
        s[2] += w * z;
        m2[0] += w * x * x;
        m2[1] += w * y * y;
        m2[2] += w * z * z;
        m2[3] += w * x * y;
        m2[4] += w * x * z;
        m2[5] += w * y * z;
      }
    }
  }
  MassProperties out;
  const double cell = h * h * h;
  out.volume = volume * cell;
  out.mass = density * out.volume;
  out.surface_area = area * cell;
  if (volume <= 0)
    return out;
  const double c[3] = {s[0] / volume, s[1] / volume, s[2] / volume};
  out.center_of_mass = {centre[0] + c[0], centre[1] + c[1], centre[2] + c[2]};
  // Central second moments, then I = ρ h³ (tr(M) 1 − M) plus each cell's own inertia.
  const double mxx = m2[0] / volume - c[0] * c[0], myy = m2[1] / volume - c[1] * c[1],
               mzz = m2[2] / volume - c[2] * c[2], mxy = m2[3] / volume - c[0] * c[1],
               mxz = m2[4] / volume - c[0] * c[2], myz = m2[5] / volume - c[1] * c[2];
  const double own = h * h / 6;
  out.inertia = {out.mass * (myy + mzz + own),
                 out.mass * (mxx + mzz + own),
                 out.mass * (mxx + myy + own),
                 -out.mass * mxy,
                 -out.mass * mxz,
                 -out.mass * myz};
  return out;
}

}  // namespace burrow::avatar
