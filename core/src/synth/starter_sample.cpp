#include "burrow/synth/starter_sample.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <numbers>
#include <random>

#include "burrow/params/parameters_io.h"
#include "burrow/segment/label_statistics.h"
#include "burrow/version.h"

namespace burrow::synth {

namespace {

struct Sphere {
  Vec3 center;  // m
  double radius;
};

double frustum_radius_at(const Container& c, double z) {
  return c.bottom_radius + (c.top_radius - c.bottom_radius) * (z - c.axis_center[2]) / c.height;
}

// Drops spheres one by one: each falls vertically until it touches the floor or an
// earlier sphere. Of several random drop positions the lowest resting place is kept, which
// packs the bed from the bottom up, as grains that roll into hollows would (without
// simulating the rolling). Deterministic for the seed.
std::vector<Sphere> deposit(const StarterOptions& o, const Container& c, std::mt19937_64& rng,
                            Progress& progress) {
  std::normal_distribution<double> radius_dist(o.grain_radius_mm * 1e-3,
                                               o.grain_radius_mm * 1e-3 * o.grain_radius_spread);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Sphere> spheres;
  const int candidates_per_grain = 40;
  for (std::int64_t g = 0; g < o.grains; ++g) {
    progress.check_cancelled();
    progress.update(double(g) / double(o.grains));
    const double r = std::clamp(radius_dist(rng), 0.5 * o.grain_radius_mm * 1e-3,
                                1.5 * o.grain_radius_mm * 1e-3);
    bool placed = false;
    Vec3 best{0, 0, std::numeric_limits<double>::infinity()};
    for (int attempt = 0; attempt < candidates_per_grain; ++attempt) {
      // Uniform over the bottom disc shrunk by r; the wall check below handles the cone.
      const double rho = (c.bottom_radius - r) * std::sqrt(unit(rng));
      const double theta = 2 * std::numbers::pi * unit(rng);
      const double x = c.axis_center[0] + rho * std::cos(theta);
      const double y = c.axis_center[1] + rho * std::sin(theta);
      double z = c.axis_center[2] + r;
      for (const Sphere& s : spheres) {
        const double dx = x - s.center[0], dy = y - s.center[1];
        const double reach = r + s.radius;
        const double d2 = dx * dx + dy * dy;
        if (d2 < reach * reach) {
          z = std::max(z, s.center[2] + std::sqrt(reach * reach - d2));
        }
      }
      if (z + r > c.axis_center[2] + c.height || rho + r > frustum_radius_at(c, z)) {
        continue;
      }
      if (z < best[2]) {
        best = {x, y, z};
        placed = true;
      }
    }
    if (!placed) {
      break;  // the container is full
    }
    spheres.push_back({best, r});
  }
  return spheres;
}

void append_sphere_avatar(AvatarSet& avatars, std::uint32_t id, const Sphere& s,
                          const Parameters& p) {
  const double spacing = s.radius / p.avatar.min_cells_per_radius;
  // Two cells of margin beyond the surface so that gradients are defined at the surface.
  const auto half_cells = static_cast<std::int64_t>(std::ceil(s.radius / spacing)) + 2;
  const std::int64_t n = 2 * half_cells + 1;
  const Vec3 origin{-double(half_cells) * spacing, -double(half_cells) * spacing,
                    -double(half_cells) * spacing};
  std::vector<float> phi(static_cast<std::size_t>(n * n * n));
  for (std::int64_t k = 0; k < n; ++k) {
    for (std::int64_t j = 0; j < n; ++j) {
      for (std::int64_t i = 0; i < n; ++i) {
        const double x = origin[0] + double(i) * spacing, y = origin[1] + double(j) * spacing,
                     z = origin[2] + double(k) * spacing;
        phi[static_cast<std::size_t>((k * n + j) * n + i)] =
            static_cast<float>(std::sqrt(x * x + y * y + z * z) - s.radius);
      }
    }
  }
  // Fibonacci lattice: nearly uniform nodes on the sphere.
  const auto count = static_cast<std::size_t>(p.avatar.surface_nodes);
  std::vector<std::array<float, 3>> nodes(count);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (std::size_t q = 0; q < count; ++q) {
    const double z = 1.0 - 2.0 * (double(q) + 0.5) / double(count);
    const double rho = std::sqrt(1.0 - z * z);
    const double theta = golden * double(q);
    nodes[q] = {float(s.radius * rho * std::cos(theta)), float(s.radius * rho * std::sin(theta)),
                float(s.radius * z)};
  }
  const double mass = p.dem.density * 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius, 3);
  const double inertia = 0.4 * mass * s.radius * s.radius;
  avatars.append(id, {n, n, n}, spacing, origin, phi, nodes, mass, s.center,
                 {inertia, inertia, inertia}, {1, 0, 0, 0});
}

}  // namespace

Project make_starter_project(const StarterOptions& o, Progress progress) {
  progress.begin_step("generating the starter sample");
  Project project;
  project.name = "starter sample (seed " + std::to_string(o.seed) + ")";
  project.parameters.seed = o.seed;
  Container& c = project.container;
  c.bottom_radius = o.container_bottom_radius_mm * 1e-3;
  c.top_radius = o.container_top_radius_mm * 1e-3;
  c.height = o.container_height_mm * 1e-3;
  c.axis_center = {c.top_radius, c.top_radius, 0};

  std::mt19937_64 rng(o.seed);
  Progress deposit_progress = progress.sub_range(0.0, 0.3);
  deposit_progress.begin_step("depositing grains");
  const std::vector<Sphere> spheres = deposit(o, c, rng, deposit_progress);

  // Voxelise: labels by voxel centre, grey by the covered fraction of a voxel, estimated
  // from the signed distance (linear partial-volume ramp one voxel wide).
  const double h = o.voxel_size_mm * 1e-3;
  const Index3 dims{static_cast<std::int64_t>(std::ceil(2 * c.top_radius / h)),
                    static_cast<std::int64_t>(std::ceil(2 * c.top_radius / h)),
                    static_cast<std::int64_t>(std::ceil(c.height / h))};
  Volume grey = Volume::allocate(dims, {h, h, h}, VoxelType::uint8);
  Volume labels = Volume::allocate(dims, {h, h, h}, VoxelType::uint32);
  grey.origin = labels.origin = {h / 2, h / 2, h / 2};
  auto grey_values = grey.as<std::uint8_t>();
  auto label_values = labels.as<std::uint32_t>();
  std::vector<double> coverage(static_cast<std::size_t>(grey.voxel_count()), 0.0);
  Progress voxel_progress = progress.sub_range(0.3, 0.7);
  voxel_progress.begin_step("voxelising");
  for (std::size_t g = 0; g < spheres.size(); ++g) {
    voxel_progress.check_cancelled();
    voxel_progress.update(double(g) / double(spheres.size()));
    const Sphere& s = spheres[g];
    Index3 lo{}, hi{};
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::max<std::int64_t>(0, std::int64_t(std::floor((s.center[d] - s.radius - h) / h)));
      hi[d] = std::min<std::int64_t>(dims[d] - 1,
                                     std::int64_t(std::ceil((s.center[d] + s.radius + h) / h)));
    }
    for (std::int64_t k = lo[2]; k <= hi[2]; ++k) {
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j) {
        for (std::int64_t i = lo[0]; i <= hi[0]; ++i) {
          const double x = grey.origin[0] + double(i) * h - s.center[0];
          const double y = grey.origin[1] + double(j) * h - s.center[1];
          const double z = grey.origin[2] + double(k) * h - s.center[2];
          const double sd = std::sqrt(x * x + y * y + z * z) - s.radius;
          const auto v = static_cast<std::size_t>((k * dims[1] + j) * dims[0] + i);
          coverage[v] = std::max(coverage[v], std::clamp(0.5 - sd / h, 0.0, 1.0));
          if (sd < 0) {
            label_values[v] = static_cast<std::uint32_t>(g + 1);
          }
        }
      }
    }
  }
  const double pore = project.parameters.normalisation.pore_grey;
  const double solid = project.parameters.normalisation.solid_grey;
  for (std::size_t v = 0; v < coverage.size(); ++v) {
    grey_values[v] = static_cast<std::uint8_t>(std::lround(pore + (solid - pore) * coverage[v]));
  }

  Scan reference;
  reference.name = "reference (generated)";
  reference.role = ScanRole::reference;
  reference.volume = std::move(grey);
  project.scans.push_back(std::move(reference));

  Progress measure_progress = progress.sub_range(0.7, 0.9);
  project.grains =
      segment::measure_labels(labels, project.parameters.dem.density, measure_progress);

  progress.sub_range(0.9, 1.0).begin_step("building avatars");
  for (std::size_t r = 0; r < project.grains.size(); ++r) {
    const std::uint32_t id = project.grains.id[r];
    append_sphere_avatar(project.avatars, id, spheres[id - 1], project.parameters);
  }
  project.excavation.removal_frame.assign(project.grains.size(), Excavation::never_removed);
  project.excavation.moved.assign(project.grains.size(), 0);

  project.set_provenance(
      make_provenance("synth", project.parameters,
                      {"generator:starter-sample seed=" + std::to_string(o.seed) +
                       " grains=" + std::to_string(spheres.size())}));
  progress.update(1.0);
  return project;
}

}  // namespace burrow::synth
