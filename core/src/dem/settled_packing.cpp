#include "burrow/dem/settled_packing.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "burrow/dem/shapes.h"
#include "burrow/error.h"
#include "burrow/params/parameters.h"
#include "burrow/synth/sphere_packing.h"

namespace burrow::dem {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

SettledPacking settle_frustum_packing(const SettledPackingOptions& options, Progress progress) {
  if (options.grains < 2 || options.nodes < 1)
    throw ParameterError("packing: " + std::to_string(options.grains) + " grains of " +
                         std::to_string(options.nodes) +
                         " nodes; expected at least 2 grains and 1 node");
  SettledPacking out;
  const auto t0 = Clock::now();
  progress.begin_step("packing");
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> size(1.15e-3, 0.06 * 1.15e-3);
  std::vector<double> radii(options.grains);
  for (double& r : radii)
    r = std::clamp(size(rng), 0.8e-3, 1.5e-3);
  // The paper's frustum (bottom radius 40 mm of top 46 mm over 100 mm), scaled so the
  // grains fill about 1.3 bottom radii of height.
  double solid = 0;
  for (double r : radii)
    solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double scale = std::cbrt(solid / 0.58 / (std::numbers::pi * 1.3 * 1.07));
  Container container{{0, 0, 0}, scale, scale * 1.15, 3 * scale};
  const synth::PackingResult packing =
      synth::pack_spheres(container, 1.3 * scale, radii, options.seed, progress.sub_range(0, 0.3));

  progress.begin_step("shapes");
  auto shapes = std::make_shared<AvatarSet>();
  constexpr int classes = 16;
  const auto [lo, hi] = std::minmax_element(packing.radii.begin(), packing.radii.end());
  const double r_lo = *lo, r_step = (*hi - *lo) / classes + 1e-12;
  const double density = Parameters{}.dem.density;
  std::vector<Vec3> class_axes;
  for (int c = 0; c < classes; ++c) {
    const double r = r_lo + c * r_step;  // the class's smallest: grains never grow
    class_axes.push_back({r, 0.9 * r, 0.8 * r});
    append_ellipsoid(*shapes, class_axes.back(), density, options.nodes);
  }
  DemModel model;
  model.shapes = shapes;
  DemState state;
  std::uniform_real_distribution<double> unit(-1, 1);
  for (std::size_t i = 0; i < options.grains; ++i) {
    const int c = std::clamp(static_cast<int>((packing.radii[i] - r_lo) / r_step), 0, classes - 1);
    model.add_body(static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(i));
  }
  state.resize(model.size());
  for (std::size_t i = 0; i < options.grains; ++i) {
    state.position[i] = packing.centers[i];
    Quat q{unit(rng), unit(rng), unit(rng), unit(rng)};
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    state.orientation[i] = {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
  }
  const Parameters p;
  model.contact.normal_stiffness = p.dem.normal_stiffness;
  model.contact.shear_stiffness = p.dem.normal_stiffness * p.dem.shear_to_normal_stiffness;
  model.contact.friction = p.dem.friction;
  model.contact.restitution = p.dem.restitution;
  model.global_damping = p.dem.global_damping;
  const double strength = capillary_bond_strength(p.bonds);
  model.bonds.enabled = true;
  model.bonds.area = p.bonds.area_mm2 * 1e-6;
  model.bonds.normal_strength = p.bonds.normal_strength_factor * strength;
  model.bonds.shear_strength = p.bonds.shear_to_normal_strength * model.bonds.normal_strength;
  model.bonds.normal_stiffness = p.bonds.stiffness_factor * strength / 70e-6;
  model.bonds.shear_stiffness = p.bonds.shear_to_normal_stiffness * model.bonds.normal_stiffness;
  model.bonds.gap = p.bonds.gap_mm * 1e-3;
  model.walls = {plane_wall({0, 0, 0}, {0, 0, 1}),
                 frustum_side_wall({0, 0, 0}, container.bottom_radius, container.top_radius,
                                   container.height)};
  model.verlet_skin = std::max(0.2 * r_lo, 1.05 * model.bonds.gap);
  model.node_skin = node_skin_per_radius * r_lo;
  model.time_step = p.dem.time_step_factor * model.stability_time_step();
  out.seconds_building = since(t0);

  // Settling. The ellipsoids sit inside their packing spheres, so the packing starts
  // loose (about 0.45 solid) and must compact by a quarter of its height before contacts
  // carry load. Under the paper's global damping (100/s) grains fall at most at g/α =
  // 0.1 m/s, too slow for a benchmark; the first three quarters of the settling steps run
  // with α = 10/s (1 m/s, which the node springs stop within 5 % of a radius), the rest
  // with the paper's α. (Settling on cheaper 60-node copies of the shapes was tried: the
  // neighbours' surfaces then rest between nodes, and switching to M nodes turns that into
  // violent overlaps.)
  progress.begin_step("settling");
  const auto t1 = Clock::now();
  const int falling_steps = options.settle_steps * 3 / 4;
  {
    DemModel falling = model;
    falling.global_damping = 10;
    falling.bonds.enabled = false;
    Simulation pre(falling, state);
    for (int k = 0; k < falling_steps; k += 50) {
      progress.check_cancelled();
      pre.step(std::min(50, falling_steps - k));
      progress.update(0.3 + 0.7 * k / std::max(1, options.settle_steps));
    }
    state = pre.state();
  }
  auto sim = std::make_unique<Simulation>(model, state);
  for (int k = falling_steps; k < options.settle_steps; k += 50) {
    progress.check_cancelled();
    sim->step(std::min(50, options.settle_steps - k));
    progress.update(0.3 + 0.7 * k / std::max(1, options.settle_steps));
  }
  progress.update(1);
  out.seconds_settling = since(t1);
  out.model = std::move(model);
  out.container = container;
  out.class_axes = std::move(class_axes);
  out.density = density;
  out.simulation = std::move(sim);
  return out;
}

}  // namespace burrow::dem
