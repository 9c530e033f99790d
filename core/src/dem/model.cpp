#include "burrow/dem/model.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "burrow/dem/contact_damping.h"
#include "burrow/dem/state.h"
#include "burrow/error.h"
#include "engine.h"

namespace burrow::dem {

using namespace detail;

Wall plane_wall(const Vec3& point, const Vec3& normal_into_sand) {
  const double n = norm(normal_into_sand);
  assert(n > 0);
  Wall w;
  w.kind = Wall::Kind::plane;
  w.normal = (1 / n) * normal_into_sand;
  w.offset = dot(w.normal, point);
  return w;
}

Wall floor_with_hole_wall(const Vec3& hole_center, double hole_radius) {
  assert(hole_radius > 0);
  Wall w;
  w.kind = Wall::Kind::floor_with_hole;
  w.center = hole_center;
  w.hole_radius = hole_radius;
  return w;
}

Wall frustum_side_wall(const Vec3& bottom_center, double bottom_radius, double top_radius,
                       double height) {
  Wall w;
  w.kind = Wall::Kind::frustum_side;
  w.center = bottom_center;
  w.bottom_radius = bottom_radius;
  w.top_radius = top_radius;
  w.height = height;
  w.tan_beta = (top_radius - bottom_radius) / height;
  w.cos_beta = 1 / std::sqrt(1 + w.tan_beta * w.tan_beta);
  w.sin_beta = w.tan_beta * w.cos_beta;
  return w;
}

void DemModel::add_body(std::uint32_t shape_index, std::uint32_t row, bool is_fixed) {
  assert(shapes && shape_index < shapes->size());
  shape.push_back(shape_index);
  grain_row.push_back(row);
  mass.push_back(shapes->mass[shape_index]);
  principal_inertia.push_back(shapes->principal_inertia[shape_index]);
  bounding_radius.push_back(shapes->bounding_radius[shape_index]);
  fixed.push_back(is_fixed ? 1 : 0);
}

double DemModel::stability_time_step() const {
  double m_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < size(); ++i)
    if (!fixed[i])
      m_min = std::min(m_min, mass[i]);
  if (!std::isfinite(m_min))
    return std::numeric_limits<double>::infinity();
  double k = contact.normal_stiffness;
  if (bonds.enabled)
    k = std::max(k, bonds.normal_stiffness);
  return std::sqrt(m_min / k);
}

double DemModel::largest_stable_time_step() const {
  double m_min = std::numeric_limits<double>::infinity();
  std::size_t moving = 0;
  for (std::size_t i = 0; i < size(); ++i)
    if (!fixed[i]) {
      m_min = std::min(m_min, mass[i]);
      ++moving;
    }
  if (!std::isfinite(m_min))
    return std::numeric_limits<double>::infinity();
  const double m_eff = moving > 1 ? 0.5 * m_min : m_min;
  double k = contact.normal_stiffness;
  if (bonds.enabled)
    k = std::max(k, bonds.normal_stiffness);
  const double nodes = static_cast<double>(std::max<std::int64_t>(1, contact.stable_contact_nodes));
  return stable_contact_time_step(m_eff, k, contact.restitution, nodes);
}

namespace {

std::string format(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

void require(bool ok, const std::string& what, double value, const std::string& expected) {
  if (!ok)
    throw ParameterError("simulation: " + what + " = " + format(value) + "; expected " + expected);
}

}  // namespace

void DemModel::validate() const {
  require(contact.normal_stiffness > 0 && std::isfinite(contact.normal_stiffness),
          "dem.normal_stiffness", contact.normal_stiffness, "a positive stiffness in N/m");
  require(contact.shear_stiffness >= 0 && std::isfinite(contact.shear_stiffness), "shear stiffness",
          contact.shear_stiffness, "a stiffness >= 0 in N/m");
  require(contact.friction >= 0 && std::isfinite(contact.friction), "dem.friction",
          contact.friction, "a coefficient >= 0");
  require(contact.restitution > 0 && contact.restitution <= 1, "dem.restitution",
          contact.restitution, "a coefficient in (0, 1]");
  require(global_damping >= 0 && std::isfinite(global_damping), "dem.global_damping",
          global_damping, "a rate >= 0 in 1/s");
  require(verlet_skin > 0 && std::isfinite(verlet_skin), "Verlet skin", verlet_skin,
          "a positive distance in m");
  require(node_skin >= 0 && std::isfinite(node_skin), "node skin", node_skin,
          "a distance >= 0 in m (0: test every node at every step)");
  for (double g : gravity)
    require(std::isfinite(g), "gravity", g, "a finite acceleration");
  if (bonds.enabled) {
    require(bonds.normal_stiffness > 0 && std::isfinite(bonds.normal_stiffness),
            "bond normal stiffness", bonds.normal_stiffness, "a positive stiffness in N/m");
    require(bonds.shear_stiffness > 0 && std::isfinite(bonds.shear_stiffness),
            "bond shear stiffness", bonds.shear_stiffness, "a positive stiffness in N/m");
    require(bonds.area > 0 && std::isfinite(bonds.area), "bonds.area", bonds.area,
            "a positive area in m^2");
    require(bonds.normal_strength >= 0 && bonds.shear_strength >= 0, "bond strength",
            std::min(bonds.normal_strength, bonds.shear_strength), "strengths >= 0 in N");
    require(bonds.gap >= 0 && bonds.gap <= verlet_skin, "bonds.gap", bonds.gap,
            "a gap >= 0 and no larger than the Verlet skin (" + format(verlet_skin) + " m)");
    require(bonds.creation_interval_steps >= 1, "bonds.creation_interval_steps",
            static_cast<double>(bonds.creation_interval_steps), "at least 1");
  }
  require(sleep.velocity >= 0 && std::isfinite(sleep.velocity), "dem.sleep_velocity",
          sleep.velocity, "a speed >= 0 in m/s (0: never sleep)");
  if (sleep.velocity > 0) {
    require(sleep.calm_steps >= 1, "dem.sleep_steps", static_cast<double>(sleep.calm_steps),
            "at least 1");
    require(sleep.sleep_ratio >= 0 && sleep.sleep_ratio <= sleep.wake_ratio &&
                std::isfinite(sleep.wake_ratio),
            "sleep ratio", sleep.sleep_ratio, "a ratio >= 0, no larger than the wake ratio");
  }
  require(!shape.empty(), "bodies", 0, "at least one body");
  require(shapes != nullptr, "shapes", 0, "a shape set");
  for (std::size_t i = 0; i < size(); ++i) {
    require(shape[i] < shapes->size(), "shape index of body " + std::to_string(i), shape[i],
            "an index below " + std::to_string(shapes->size()));
    const auto view = shapes->view(shape[i]);
    require(!view.nodes.empty(), "surface nodes of body " + std::to_string(i), 0,
            "at least one node");
    require(mass[i] > 0 && std::isfinite(mass[i]), "mass of body " + std::to_string(i), mass[i],
            "a positive mass in kg");
    for (double I : principal_inertia[i])
      require(I > 0 && std::isfinite(I), "inertia of body " + std::to_string(i), I,
              "positive principal moments in kg m^2");
  }
  if (fire.enabled) {
    require(fire.mixing_start > 0 && fire.mixing_start < 1, "FIRE mixing share", fire.mixing_start,
            "a share in (0, 1)");
    require(fire.mixing_decay > 0 && fire.mixing_decay <= 1, "FIRE mixing decay", fire.mixing_decay,
            "a factor in (0, 1]");
    require(fire.step_growth >= 1 && std::isfinite(fire.step_growth), "FIRE step growth",
            fire.step_growth, "a factor of at least 1");
    require(fire.step_shrink > 0 && fire.step_shrink < 1, "FIRE step shrink", fire.step_shrink,
            "a factor in (0, 1)");
    require(fire.min_step_fraction > 0 && fire.min_step_fraction <= 1, "FIRE smallest step",
            fire.min_step_fraction, "a fraction of the time step in (0, 1]");
  }
  require(contact.stable_contact_nodes >= 1, "dem.stable_contact_nodes",
          static_cast<double>(contact.stable_contact_nodes), "at least 1");
  require(time_step > 0 && std::isfinite(time_step), "time step", time_step,
          "a positive step in s");
  const double base = stability_time_step();
  const double limit = largest_stable_time_step();
  if (!(time_step <= limit))
    throw ParameterError(
        "simulation: time step = " + format(time_step) + " s (factor " + format(time_step / base) +
        " of sqrt(m_min / kn) = " + format(base) + " s); expected at most " + format(limit) +
        " s (factor " + format(limit / base) + "): above it a flat contact of " +
        std::to_string(contact.stable_contact_nodes) +
        " nodes (dem.stable_contact_nodes) between the lightest grains, with the dashpot of "
        "restitution " +
        format(contact.restitution) + ", grows without bound in the explicit integration");
}

void DemState::resize(std::size_t bodies) {
  position.resize(bodies, {0, 0, 0});
  orientation.resize(bodies, {1, 0, 0, 0});
  velocity.resize(bodies, {0, 0, 0});
  angular_velocity.resize(bodies, {0, 0, 0});
  alive.resize(bodies, 1);
  external_force.resize(bodies, {0, 0, 0});
  sleep.resize(bodies, 0);
  calm_steps.resize(bodies, 0);
}

}  // namespace burrow::dem
