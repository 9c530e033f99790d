#pragma once
// A test scene shared by the engine's tests: forty ellipsoids dropped into a frustum, with
// friction, damping and bonds.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>

#include "burrow/dem/model.h"
#include "burrow/dem/shapes.h"
#include "burrow/dem/simulation.h"
#include "burrow/dem/state.h"

namespace burrow::dem::test_scenes {

struct Drop {
  DemModel model;
  DemState state;
  Drop() {
    auto shapes = std::make_shared<AvatarSet>();
    append_ellipsoid(*shapes, {1.1e-3, 1e-3, 0.85e-3}, 2650, 200);
    append_ellipsoid(*shapes, {1e-3, 0.9e-3, 0.8e-3}, 2650, 200);
    model.shapes = shapes;
    for (int i = 0; i < 40; ++i)
      model.add_body(i % 2, i);
    state.resize(40);
    for (int i = 0; i < 40; ++i) {
      const int x = i % 4, y = (i / 4) % 4, z = i / 16;
      state.position[i] = {(x - 1.5) * 2.3e-3, (y - 1.5) * 2.3e-3, 1.2e-3 + z * 2.3e-3};
      const double a = 0.3 * i;
      state.orientation[i] = {std::cos(a), std::sin(a) * 0.6, std::sin(a) * 0.8, 0};
    }
    model.walls = {plane_wall({0, 0, 0}, {0, 0, 1}),
                   frustum_side_wall({0, 0, 0}, 6.5e-3, 7.5e-3, 20e-3)};
    model.bonds.enabled = true;
    model.bonds.normal_stiffness = 1e2;
    model.bonds.shear_stiffness = 80;
    model.bonds.normal_strength = 7.6e-4;
    model.bonds.shear_strength = 6e-4;
    model.bonds.area = 1e-6;
    model.bonds.gap = 0.28e-3;
    model.verlet_skin = 0.3e-3;
    model.time_step = 0.15 * model.stability_time_step();
  }
};

inline double distance(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

/// The largest distance between a body's positions in two states (both alive).
inline double largest_distance(const DemState& a, const DemState& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a.alive[i] && b.alive[i])
      worst = std::max(worst, distance(a.position[i], b.position[i]));
  return worst;
}

/// The bottom-layer grain nearest the axis: taken out, the grains on it lose their support.
inline std::uint32_t supporting_grain(const DemState& s) {
  const auto depth = [&](std::uint32_t i) {
    return s.position[i][2] + 0.3 * std::hypot(s.position[i][0], s.position[i][1]);
  };
  std::uint32_t victim = 0;
  for (std::uint32_t i = 1; i < s.size(); ++i)
    if (depth(i) < depth(victim))
      victim = i;
  return victim;
}

/// Steps in chunks of 100 until the simulate stage's criterion holds (KE below 10⁻¹² J,
/// largest unbalanced force below `tolerance` of the mean contact force); the steps taken,
/// or -1.
inline std::int64_t run_to_rest(Simulation& sim, std::int64_t max_steps, double tolerance) {
  for (std::int64_t steps = 0; steps < max_steps; steps += 100) {
    sim.step(100);
    if (sim.energies().kinetic() < 1e-12 && sim.statistics().unbalanced_force_ratio < tolerance)
      return steps + 100;
  }
  return -1;
}

/// The drop run with the damped dynamics to rest (about 130,000 steps), as a checkpoint:
/// tests continue from it with other laws (sleeping, FIRE).
inline const std::string& settled_drop(double tolerance) {
  static const std::string saved = [&] {
    Drop d;
    Simulation sim(d.model, d.state);
    EXPECT_GT(run_to_rest(sim, 300'000, tolerance), 0);
    EXPECT_GT(sim.statistics().contacts, 40u);  // a packing, not grains in flight
    std::stringstream out;
    sim.save(out);
    return out.str();
  }();
  return saved;
}

}  // namespace burrow::dem::test_scenes
