#pragma once
// What the verification cases share (verification.cpp, verification_production.cpp): a
// small scene assembled body by body and the record of one comparison.

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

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
