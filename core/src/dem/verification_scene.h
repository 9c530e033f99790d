#pragma once
// What the verification cases share (verification.cpp, verification_production.cpp): a
// small scene assembled body by body and the record of one comparison.

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "burrow/dem/shapes.h"
#include "burrow/dem/simulation.h"
#include "burrow/dem/verification.h"

namespace burrow::dem::detail {

inline constexpr double density = 2650;
inline constexpr double radius = 1e-3;

/// A small scene assembled body by body: no global damping, no walls, a 0.3 mm skin.
struct Scene {
  std::shared_ptr<AvatarSet> shapes = std::make_shared<AvatarSet>();
  DemModel model;
  DemState state;

  Scene() {
    model.shapes = shapes;
    model.global_damping = 0;
    model.verlet_skin = 0.3e-3;
  }
  std::uint32_t add(std::uint32_t shape, const Vec3& x, bool fixed = false) {
    model.add_body(shape, static_cast<std::uint32_t>(model.size()), fixed);
    state.resize(model.size());
    state.position.back() = x;
    return static_cast<std::uint32_t>(model.size() - 1);
  }
  [[nodiscard]] Simulation build() const { return Simulation(model, state); }
};

inline constexpr double bonded_pair_gap = 0.1e-3;  ///< m, between the bonded spheres

/// Two kinematic spheres of `radius`, 500 nodes and one more on the line of centres (so the
/// closest points and the bond centre lie on it), `bonded_pair_gap` apart along x, with a
/// parallel bond law (k̄n A = 10⁴ N/m, A = 1 mm², made once at step 0), no gravity and a
/// step of 1 µs. The second sphere is the one the cases move.
inline Scene bonded_pair(double shear_stiffness, double normal_strength, double shear_strength) {
  Scene scene;
  std::vector<Vec3> directions = fibonacci_directions(500);
  directions.push_back({1, 0, 0});
  const auto shape = append_sphere(*scene.shapes, radius, density, directions, 40);
  scene.add(shape, {0, 0, 0}, true);
  scene.add(shape, {2 * radius + bonded_pair_gap, 0, 0}, true);
  BondLaw& law = scene.model.bonds;
  law.enabled = true;
  law.normal_stiffness = 1e4;
  law.shear_stiffness = shear_stiffness;
  law.area = 1e-6;
  law.normal_strength = normal_strength;
  law.shear_strength = shear_strength;
  law.gap = 0.28e-3;
  law.creation_interval_steps = 1000000;
  scene.model.gravity = {0, 0, 0};
  scene.model.time_step = 1e-6;
  return scene;
}

inline VerificationCase make_case(std::string name, std::string description, double measured,
                                  double expected, double tolerance) {
  VerificationCase c{
      std::move(name), std::move(description), measured, expected, 0, tolerance, false};
  c.relative_error = std::abs(measured - expected) / std::abs(expected);
  c.passed = std::isfinite(measured) && c.relative_error <= tolerance;
  return c;
}

using CaseFunction = std::function<VerificationCase()>;

/// The cases at production conditions (the default parameters' stiffness, friction,
/// restitution, damping and step), in the order they run.
[[nodiscard]] std::vector<std::pair<std::string, CaseFunction>> production_cases();

}  // namespace burrow::dem::detail
