#include "burrow/synth/granular_sample.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace burrow::synth {

double GranularSample::signed_distance(std::size_t g, const Vec3& x, double stop_above) const {
  const Vec3& c = center[g];
  const auto& R = rotation[g];
  const double wx = x[0] - c[0], wy = x[1] - c[1], wz = x[2] - c[2];
  // Local coordinates p = Rᵀ (x − c).
  const double px = R[0] * wx + R[3] * wy + R[6] * wz;
  const double py = R[1] * wx + R[4] * wy + R[7] * wz;
  const double pz = R[2] * wx + R[5] * wy + R[8] * wz;
  const Vec3& ax = semi_axes[g];
  const double length = std::sqrt(px * px + py * py + pz * pz);
  double d;
  if (length < 1e-12) {
    d = -ax[2];
  } else {
    const double k = std::sqrt((px / ax[0]) * (px / ax[0]) + (py / ax[1]) * (py / ax[1]) +
                               (pz / ax[2]) * (pz / ax[2]));
    const double ux = px / length, uy = py / length, uz = pz / length;
    double bump = 0;
    for (const Vec3& dir : bump_direction[g]) {
      const double cosine = ux * dir[0] + uy * dir[1] + uz * dir[2];
      bump += cosine * cosine * cosine * cosine - 0.2;  // mean of cos⁴ over the sphere is 1/5
    }
    const double surface_scale = 1.0 + bump_amplitude[g] * bump;
    d = length * (1.0 - surface_scale / k);
  }
  if (d >= stop_above)
    return d;  // the planes can only move the surface inwards
  for (auto p = plane_offset[g]; p < plane_offset[g + 1]; ++p) {
    const auto& n = planes[p];
    d = std::max(d, n[0] * x[0] + n[1] * x[1] + n[2] * x[2] - n[3]);
  }
  return d;
}

namespace {

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d v(normal(rng), normal(rng), normal(rng));
  return v.normalized();
}

}  // namespace

GranularSample make_granular_sample(const Container& container, double fill_height,
                                    std::span<const Vec3> centers, std::span<const double> radii,
                                    const GrainShapeOptions& o, std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x9E3779B97F4A7C15ull);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  GranularSample s;
  s.container = container;
  s.fill_height = fill_height;
  const std::size_t n = centers.size();
  s.center.assign(centers.begin(), centers.end());
  s.rotation.resize(n);
  s.semi_axes.resize(n);
  s.bump_direction.resize(n);
  s.bump_amplitude.resize(n);
  s.bounding_radius.resize(n);

  std::vector<std::vector<std::array<double, 4>>> fracture(n);
  for (std::size_t g = 0; g < n; ++g) {
    const double e = o.elongation_min + (o.elongation_max - o.elongation_min) * unit(rng);
    const double f = o.flatness_min + (o.flatness_max - o.flatness_min) * unit(rng);
    const double r = o.inflation * radii[g];
    const double a = r / std::cbrt(e * e * f);
    s.semi_axes[g] = {a, a * e, a * e * f};
    // Uniform random rotation from a random unit quaternion.
    std::normal_distribution<double> normal(0.0, 1.0);
    const double qw = normal(rng), qx = normal(rng), qy = normal(rng), qz = normal(rng);
    const Eigen::Quaterniond q = Eigen::Quaterniond(qw, qx, qy, qz).normalized();
    const Eigen::Matrix3d R = q.toRotationMatrix();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        s.rotation[g][static_cast<std::size_t>(3 * i + j)] = R(i, j);
    for (auto& dir : s.bump_direction[g]) {
      const Eigen::Vector3d v = random_unit(rng);
      dir = {v.x(), v.y(), v.z()};
    }
    s.bump_amplitude[g] = o.bump_amplitude * (0.5 + unit(rng));
    s.bounding_radius[g] = a * (1.0 + 3 * 0.8 * s.bump_amplitude[g]);
    // Fracture planes n·x ≤ depth · support(n), support of the ellipsoid h(n) = |A n|.
    const int planes =
        o.fracture_planes_min +
        static_cast<int>(unit(rng) * (o.fracture_planes_max - o.fracture_planes_min + 1));
    for (int k = 0; k < planes; ++k) {
      const Eigen::Vector3d local = random_unit(rng);
      const Eigen::Vector3d scaled(local.x() * s.semi_axes[g][0], local.y() * s.semi_axes[g][1],
                                   local.z() * s.semi_axes[g][2]);
      const double depth =
          o.fracture_depth_min + (o.fracture_depth_max - o.fracture_depth_min) * unit(rng);
      const Eigen::Vector3d world = R * local;
      const Eigen::Vector3d c(centers[g][0], centers[g][1], centers[g][2]);
      fracture[g].push_back(
          {world.x(), world.y(), world.z(), world.dot(c) + depth * scaled.norm()});
    }
  }

  // Neighbours whose enclosing spheres meet, found on a cell grid; each pair cuts both
  // grains along its radical plane.
  const double reach = 2 * *std::max_element(s.bounding_radius.begin(), s.bounding_radius.end());
  Vec3 lo = s.center.front();
  for (const auto& c : s.center)
    for (int d = 0; d < 3; ++d)
      lo[d] = std::min(lo[d], c[d]);
  Vec3 hi = lo;
  for (const auto& c : s.center)
    for (int d = 0; d < 3; ++d)
      hi[d] = std::max(hi[d], c[d]);
  std::array<int, 3> cells{};
  for (int d = 0; d < 3; ++d)
    cells[d] = std::max(1, static_cast<int>((hi[d] - lo[d]) / reach) + 1);
  auto cell_index = [&](const Vec3& x, int d) {
    return std::clamp(static_cast<int>((x[d] - lo[d]) / reach), 0, cells[d] - 1);
  };
  std::vector<std::vector<std::uint32_t>> bins(static_cast<std::size_t>(cells[0]) * cells[1] *
                                               cells[2]);
  for (std::size_t g = 0; g < n; ++g) {
    bins[static_cast<std::size_t>(
             (cell_index(s.center[g], 2) * cells[1] + cell_index(s.center[g], 1)) * cells[0] +
             cell_index(s.center[g], 0))]
        .push_back(static_cast<std::uint32_t>(g));
  }
  std::vector<std::vector<std::array<double, 4>>> cuts(n);
  for (std::size_t g = 0; g < n; ++g) {
    const Vec3& ci = s.center[g];
    const int cx = cell_index(ci, 0), cy = cell_index(ci, 1), cz = cell_index(ci, 2);
    for (int z = std::max(0, cz - 1); z <= std::min(cells[2] - 1, cz + 1); ++z)
      for (int y = std::max(0, cy - 1); y <= std::min(cells[1] - 1, cy + 1); ++y)
        for (int x = std::max(0, cx - 1); x <= std::min(cells[0] - 1, cx + 1); ++x)
          for (const std::uint32_t h :
               bins[static_cast<std::size_t>((z * cells[1] + y) * cells[0] + x)]) {
            if (h <= g)
              continue;
            const Vec3& cj = s.center[h];
            const double dx = cj[0] - ci[0], dy = cj[1] - ci[1], dz = cj[2] - ci[2];
            const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
            if (d >= s.bounding_radius[g] + s.bounding_radius[h])
              continue;
            const double ri = radii[g], rj = radii[h];
            const double t = (d * d + ri * ri - rj * rj) / (2 * d);  // from ci along ci→cj
            const double nx = dx / d, ny = dy / d, nz = dz / d;
            const double at_plane = nx * ci[0] + ny * ci[1] + nz * ci[2] + t;
            cuts[g].push_back({nx, ny, nz, at_plane});
            cuts[h].push_back({-nx, -ny, -nz, -at_plane});
          }
  }
  for (std::size_t g = 0; g < n; ++g) {
    s.planes.insert(s.planes.end(), cuts[g].begin(), cuts[g].end());
    s.planes.insert(s.planes.end(), fracture[g].begin(), fracture[g].end());
    s.plane_offset.push_back(s.planes.size());
  }
  return s;
}

}  // namespace burrow::synth
