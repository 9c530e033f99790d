// The verification cases of notes/lsdem.md, each a small scene with an analytic answer.

#include "burrow/dem/verification.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>

#include "burrow/dem/contact_damping.h"
#include "burrow/dem/shapes.h"
#include "burrow/dem/simulation.h"
#include "burrow/error.h"
#include "vec_math.h"
#include "verification_scene.h"

namespace burrow::dem {

using namespace detail;

namespace {

VerificationCase free_fall() {
  Scene scene;
  scene.add(append_sphere(*scene.shapes, radius, density, fibonacci_directions(100)), {0, 0, 1});
  scene.model.time_step = 1e-5;
  Simulation sim = scene.build();
  sim.step(10000);
  const double t = sim.state().time;
  return make_case("free_fall", "drop after 0.1 s from rest (m) vs g t²/2",
                   1 - sim.state().position[0][2], 9.81 * t * t / 2, 1e-9);
}

/// Settles a sphere of `nodes` uniform nodes on a plane with soft node springs; returns
/// the measured and the expected penetration √(4 R m g / (kn N)).
std::pair<double, double> sphere_on_plane_depth(std::size_t nodes) {
  Scene scene;
  scene.add(append_sphere(*scene.shapes, radius, density, fibonacci_directions(nodes)),
            {0, 0, radius});
  scene.model.walls.push_back(plane_wall({0, 0, 0}, {0, 0, 1}));
  scene.model.contact.normal_stiffness = 0.2;
  scene.model.contact.shear_stiffness = 0.16;
  scene.model.global_damping = 100;
  scene.model.time_step = 1e-4;
  Simulation sim = scene.build();
  sim.step(20000);
  const double m = scene.model.mass[0];
  const double expected = std::sqrt(
      4 * radius * m * 9.81 / (scene.model.contact.normal_stiffness * static_cast<double>(nodes)));
  return {radius - sim.state().position[0][2], expected};
}

VerificationCase sphere_on_plane(std::size_t nodes, double tolerance) {
  const auto [measured, expected] = sphere_on_plane_depth(nodes);
  return make_case("sphere_on_plane_nodes_" + std::to_string(nodes),
                   "resting penetration (m) of a sphere with " + std::to_string(nodes) +
                       " nodes vs sqrt(4 R m g / (kn N))",
                   measured, expected, tolerance);
}

/// Head-on collision of a one-node sphere with a resting sphere: the contact is one node,
/// a linear spring-dashpot, whose rebound and duration are known exactly. The target's
/// grid is fine (80 cells per radius) because the trilinear gradient on a grid line tilts
/// the normal by about h / 2R, which costs e a relative error of order (h / R)².
struct Collision {
  double restitution, contact_time, expected_restitution, expected_time;
};

Collision head_on_collision() {
  Scene scene;
  const auto probe = append_sphere(*scene.shapes, radius, density, fibonacci_directions(1));
  const auto target = append_sphere(*scene.shapes, radius, density, fibonacci_directions(500), 80);
  scene.add(probe, {0, 0, 0});
  scene.add(target, {2 * radius, 0, 0});
  const double v_in = 0.1;
  scene.state.velocity[0] = {v_in, 0, 0};
  scene.model.gravity = {0, 0, 0};
  scene.model.contact.friction = 0;
  scene.model.time_step = 1e-8;
  Simulation sim = scene.build();
  std::int64_t in_contact = 0;
  bool touched = false;
  for (int k = 0; k < 20000; ++k) {
    sim.step();
    if (sim.statistics().contacts > 0) {
      touched = true;
      ++in_contact;
    } else if (touched) {
      break;
    }
  }
  const double m_eff =
      scene.model.mass[0] * scene.model.mass[1] / (scene.model.mass[0] + scene.model.mass[1]);
  const double e = scene.model.contact.restitution, k = scene.model.contact.normal_stiffness;
  // The clamped spring-dashpot (contact_damping.h): the contact ends where k δ + c δ̇ = 0,
  // at the phase u = π − atan2(2ζs, 1 − 2ζ²) of the damped oscillation (s = √(1 − ζ²)).
  const double zeta = damping_ratio_for_restitution(e);
  const double s = std::sqrt(1 - zeta * zeta);
  const double omega = std::sqrt(k / m_eff) * s;
  const double phase = std::numbers::pi - std::atan2(2 * zeta * s, 1 - 2 * zeta * zeta);
  // The force ends there with the node still δ* = v (e^(−ζ u / s) / ω_d) sin u deep; the
  // grains part at the rebound speed e v over that depth, and the contact (a node inside
  // the other grain) lasts until then.
  const double decay = std::exp(-zeta * phase / s);
  const double depth_left = v_in * decay / omega * std::sin(phase);
  const double geometric = phase / omega + depth_left / (e * v_in);
  const auto& v = sim.state().velocity;
  return {(v[1][0] - v[0][0]) / v_in, static_cast<double>(in_contact) * scene.model.time_step, e,
          geometric};
}

VerificationCase restitution() {
  const Collision c = head_on_collision();
  return make_case("restitution", "rebound / approach speed of a head-on point contact vs e",
                   c.restitution, c.expected_restitution, 2e-3);
}

VerificationCase contact_time() {
  const Collision c = head_on_collision();
  return make_case("contact_time",
                   "duration (s) of a head-on point contact (a node inside the other grain) vs "
                   "the clamped spring-dashpot's, until the grains part",
                   c.contact_time, c.expected_time, 2e-3);
}

/// Frictionless, undamped spheres bouncing on the floor and off the side walls of a box,
/// never touching each other: the largest relative deviation of the total energy from
/// its initial value over the run. (Between grains the force kn φ ∇φ/|∇φ| of a trilinear
/// level set is not exactly the gradient of ½ kn φ², which leaves an energy error of order
/// the level set's own, independent of dt; walls are analytic, so what remains here is
/// the integrator's.)
double energy_drift(double time_step, double duration) {
  Scene scene;
  const auto shape = append_sphere(*scene.shapes, radius, density, fibonacci_directions(300));
  const double half = 3e-3;
  scene.model.walls = {plane_wall({0, 0, 0}, {0, 0, 1}), plane_wall({-half, 0, 0}, {1, 0, 0}),
                       plane_wall({half, 0, 0}, {-1, 0, 0}), plane_wall({0, -half, 0}, {0, 1, 0}),
                       plane_wall({0, half, 0}, {0, -1, 0})};
  const Vec3 starts[4] = {{-1.8e-3, -1.8e-3, 2e-3},
                          {1.8e-3, -1.8e-3, 4.5e-3},
                          {-1.8e-3, 1.8e-3, 7e-3},
                          {1.8e-3, 1.8e-3, 9.5e-3}};
  for (int i = 0; i < 4; ++i) {
    scene.add(shape, starts[i]);
    scene.state.velocity[i] = {0.01 * (starts[i][0] > 0 ? 1 : -1),
                               0.008 * (starts[i][1] > 0 ? 1 : -1), 0};
  }
  scene.model.contact.restitution = 1;
  scene.model.contact.friction = 0;
  scene.model.contact.shear_stiffness = 0;
  scene.model.time_step = time_step;
  Simulation sim = scene.build();
  sim.step(1);
  const double e0 = sim.energies().total();
  double worst = 0;
  const auto steps = static_cast<std::int64_t>(duration / time_step);
  for (std::int64_t k = 1; k < steps; ++k) {
    sim.step();
    worst = std::max(worst, std::abs(sim.energies().total() - e0));
  }
  return worst / std::abs(e0);
}

VerificationCase energy_conservation() {
  return make_case("energy_conservation",
                   "1 + largest relative drift of the total energy (no damping, no friction)",
                   1 + energy_drift(2e-6, 0.05), 1, 2e-3);
}

VerificationCase energy_drift_order() {
  // Least-squares slope of log(drift) against log(dt) over four halvings: one halving
  // alone is noisy, since the largest deviation depends on where steps fall in contacts.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const int n = 4;
  for (int i = 0; i < n; ++i) {
    const double dt = 4e-6 / std::pow(2.0, i);
    const double x = std::log2(dt), y = std::log2(energy_drift(dt, 0.05));
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  return make_case(
      "energy_drift_order",
      "slope of log energy drift vs log dt over dt = 4, 2, 1, 0.5 us (second order: 2)", slope, 2,
      0.15);
}

/// Three ellipsoids colliding in free space with friction and damping of the contacts.
struct Momenta {
  double linear, angular;
};

Momenta momentum_change() {
  Scene scene;
  const auto shape = append_ellipsoid(*scene.shapes, {1.2e-3, 1e-3, 0.8e-3}, density, 400);
  scene.add(shape, {0, 0, 0});
  scene.add(shape, {2.3e-3, 0.4e-3, 0.2e-3});
  scene.add(shape, {0.9e-3, 2.2e-3, -0.3e-3});
  scene.state.velocity = {{0.05, 0.02, 0}, {-0.04, 0, 0.01}, {0, -0.05, 0.01}};
  scene.state.angular_velocity = {{0, 0, 20}, {10, 0, 0}, {0, -15, 5}};
  scene.state.orientation[1] = normalised({0.9, 0.3, 0.1, 0.2});
  scene.state.orientation[2] = normalised({0.7, -0.2, 0.5, 0.1});
  scene.model.gravity = {0, 0, 0};
  scene.model.time_step = 5e-7;
  Simulation sim = scene.build();
  const auto momenta = [&](Vec3& p, Vec3& l) {
    p = l = Vec3{0, 0, 0};
    const DemState& s = sim.state();
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double m = scene.model.mass[i];
      p += m * s.velocity[i];
      const Mat3 R = rotation_matrix(s.orientation[i]);
      l += cross(s.position[i], m * s.velocity[i]) +
           mul(R, hadamard(scene.model.principal_inertia[i], s.angular_velocity[i]));
    }
  };
  sim.step(1);  // after the half kick, velocities are half-step ones from here on
  Vec3 p0, l0, p1, l1;
  momenta(p0, l0);
  sim.step(4000);
  momenta(p1, l1);
  return {norm(p1 - p0) / norm(p0), norm(l1 - l0) / norm(l0)};
}

VerificationCase linear_momentum() {
  return make_case("linear_momentum", "1 + relative change of the total linear momentum",
                   1 + momentum_change().linear, 1, 1e-12);
}

VerificationCase angular_momentum() {
  return make_case("angular_momentum", "1 + relative change of the total angular momentum",
                   1 + momentum_change().angular, 1, 1e-6);
}

/// A sphere of 2,000 nodes launched sliding on a plane with soft node springs (kn = 0.2
/// N/m, so that some thirty nodes share the load): friction slows it and spins it up until
/// it rolls, after t = 2 v0 / (7 μ g), at 5/7 of its speed. At the production stiffness a
/// rolling sphere of nodes is a polygon: it hops from node to node (the hop, R θ²/8 ≈ 0.8 µm
/// for 2,000 nodes, is 200 times its resting depth), and friction acts only while it lands.
struct Rolling {
  double speed_ratio, slip_time, expected_slip_time;
};

Rolling roll() {
  // Settle on the plane first (damped), then launch without global damping.
  Scene scene;
  scene.add(append_sphere(*scene.shapes, radius, density, fibonacci_directions(2000)),
            {0, 0, radius});
  scene.model.walls.push_back(plane_wall({0, 0, 0}, {0, 0, 1}));
  scene.model.contact.normal_stiffness = 0.2;
  scene.model.contact.shear_stiffness = 0.16;
  scene.model.contact.friction = 0.3;
  // No normal dashpot: its force on the nodes entering the front of the contact patch
  // would be a viscous rolling resistance, which the 5/7 law assumes away.
  scene.model.contact.restitution = 1;
  scene.model.global_damping = 100;
  scene.model.time_step = 2e-5;
  DemState settled;
  {
    Simulation sim = scene.build();
    sim.step(40000);
    settled = sim.state();
  }
  scene.model.global_damping = 0;
  settled.synchronised = true;
  const double v0 = 0.1;
  settled.velocity[0] = {v0, 0, 0};
  settled.angular_velocity[0] = {0, 0, 0};
  Simulation sim(scene.model, settled);
  const double slip_time = 2 * v0 / (7 * 0.3 * 9.81);
  const auto steps = static_cast<std::int64_t>(2 * slip_time / scene.model.time_step);
  const double launched = settled.time;
  double slip_end = 0;
  for (std::int64_t k = 0; k < steps; ++k) {
    sim.step();
    // The contact point's speed: v − ω_y R (ω in the body frame, which turns about y only).
    const double slip = sim.state().velocity[0][0] - sim.state().angular_velocity[0][1] * radius;
    if (slip_end == 0 && slip < 1e-3 * v0)
      slip_end = sim.state().time - launched;
  }
  return {sim.state().velocity[0][0] / v0, slip_end, slip_time};
}

VerificationCase rolling() {
  return make_case("rolling_5_7", "speed after sliding turns to rolling / initial speed vs 5/7",
                   roll().speed_ratio, 5.0 / 7.0, 0.02);
}

VerificationCase rolling_slip_time() {
  const Rolling r = roll();
  return make_case("rolling_slip_time",
                   "time (s) a launched sphere slides before it rolls vs 2 v0 / (7 mu g)",
                   r.slip_time, r.expected_slip_time, 0.02);
}

/// A torque-free body with principal moments 1 : 2 : 3, spun about `axis`.
Simulation spinning_body(int axis, double& steps_dt) {
  Scene scene;
  scene.add(append_sphere(*scene.shapes, radius, density, fibonacci_directions(10)), {0, 0, 0});
  scene.model.principal_inertia[0] = {1e-10, 2e-10, 3e-10};
  scene.model.contact.normal_stiffness = 1e-3;  // no contacts; only the step limit reads it
  scene.model.gravity = {0, 0, 0};
  scene.model.time_step = 1e-4;
  Vec3 w{0.01, 0.01, 0.01};
  w[axis] = 10;
  scene.state.angular_velocity[0] = w;
  steps_dt = scene.model.time_step;
  return scene.build();
}

VerificationCase dzhanibekov_flip() {
  double dt = 0;
  Simulation sim = spinning_body(1, dt);
  double lowest = 1;
  for (int k = 0; k < 30000; ++k) {
    sim.step();
    lowest = std::min(lowest, sim.state().angular_velocity[0][1] / 10);
  }
  return make_case("dzhanibekov_flip",
                   "lowest ω₂/ω₂(0) spinning about the intermediate axis (a flip: −1)", lowest, -1,
                   0.02);
}

VerificationCase stable_axis(int axis, const std::string& name) {
  double dt = 0;
  Simulation sim = spinning_body(axis, dt);
  const Vec3 I = sim.model().principal_inertia[0];
  const auto invariants = [&](double& energy, double& momentum) {
    const Vec3& w = sim.state().angular_velocity[0];
    energy = 0.5 * dot(hadamard(I, w), w);
    momentum = norm(hadamard(I, w));
  };
  double e0, l0;
  invariants(e0, l0);
  double worst = 0;
  for (int k = 0; k < 30000; ++k) {
    sim.step();
    double e, l;
    invariants(e, l);
    worst = std::max({worst, std::abs(e / e0 - 1), std::abs(l / l0 - 1)});
  }
  return make_case(name, "1 + largest relative change of E and |L| spinning about that axis",
                   1 + worst, 1, 1e-9);
}

/// Two bonded spheres, the first clamped, the second driven kinematically; the bond's
/// largest load before it breaks.
enum class BondLoad { tension, shear, bending };

struct BondBreak {
  double measured, expected;
};

BondBreak bond_break(BondLoad load) {
  Scene scene = bonded_pair(8e3, 1e-3, 0.8e-3);
  const BondLaw& law = scene.model.bonds;
  const double gap = bonded_pair_gap;
  const double r_bar = std::sqrt(law.area / std::numbers::pi);
  const double I = std::numbers::pi * std::pow(r_bar, 4) / 4;
  const Vec3 center{radius + gap / 2, 0, 0};
  double expected = 0;
  switch (load) {
    case BondLoad::tension:
      scene.state.velocity[1] = {2e-5, 0, 0};
      expected = law.normal_strength;
      break;
    case BondLoad::shear:
      scene.state.velocity[1] = {0, 2e-5, 0};
      expected = law.shear_strength;
      break;
    case BondLoad::bending: {
      const Vec3 w{0, 0, 0.02};  // rad/s, about the bond centre
      scene.state.angular_velocity[1] = w;
      scene.state.velocity[1] = cross(w, scene.state.position[1] - center);
      expected = law.normal_strength / law.area * I / r_bar;
      break;
    }
  }
  Simulation sim = scene.build();
  double largest = 0;
  for (int k = 0; k < 1000000; ++k) {
    sim.step();
    const SimulationFrame f = sim.frame(0);
    if (f.bonds.empty() || !f.bonds[0].intact)
      break;
    const BondRecord& b = f.bonds[0];
    const double value = load == BondLoad::tension ? -b.normal_force[0]
                         : load == BondLoad::shear ? norm(b.shear_force)
                                                   : norm(b.moment);
    largest = std::max(largest, value);
  }
  return {largest, expected};
}

VerificationCase bond_tension() {
  const BondBreak b = bond_break(BondLoad::tension);
  return make_case("bond_tension", "largest tension (N) a pulled bond carries vs sigma_c A",
                   b.measured, b.expected, 1e-3);
}
VerificationCase bond_shear() {
  const BondBreak b = bond_break(BondLoad::shear);
  return make_case("bond_shear", "largest shear force (N) a sheared bond carries vs tau_c A",
                   b.measured, b.expected, 1e-3);
}
VerificationCase bond_bending() {
  const BondBreak b = bond_break(BondLoad::bending);
  return make_case("bond_bending", "largest moment (N m) a bent bond carries vs sigma_c I / R",
                   b.measured, b.expected, 2e-3);
}

/// A clamped chain of bonded spheres loaded at its tip: the static deflection of the
/// Euler–Bernoulli cantilever F L³ / (3 E I) with E I = k̄n I ℓ (a bond's moment stiffness
/// times the centre spacing ℓ), L = N ℓ for N bonds. The chain bends at N discrete joints
/// and its bonds also shear (compliance 1/k̄s A per bond): the discrete sum gives the
/// continuum value times (1 − 1/4N²) plus N F / (k̄s A), here 0.25 % and 10⁻⁵ of it.
VerificationCase cantilever() {
  Scene scene;
  std::vector<Vec3> directions = fibonacci_directions(60);
  directions.push_back({1, 0, 0});
  directions.push_back({-1, 0, 0});
  const auto shape = append_sphere(*scene.shapes, radius, density, directions, 20);
  const double gap = 0.1e-3, spacing = 2 * radius + gap;
  const int bonds = 10;
  for (int i = 0; i <= bonds; ++i)
    scene.add(shape, {i * spacing, 0, 0}, i == 0);
  BondLaw& law = scene.model.bonds;
  law.enabled = true;
  law.normal_stiffness = 1e3;
  law.shear_stiffness = 8e4;  // stiff in shear: the test is about bending
  law.area = 1e-6;
  law.normal_strength = law.shear_strength = 1e3;  // never breaks here
  law.gap = 0.28e-3;
  law.creation_interval_steps = 1000000000;
  scene.model.gravity = {0, 0, 0};
  scene.model.global_damping = 80;  // about critical for the first bending mode (42 rad/s)
  scene.model.time_step = 1e-6;
  const double force = 1e-5;  // N, down, at the tip
  scene.state.external_force.back() = {0, 0, -force};
  Simulation sim = scene.build();
  sim.step(400000);
  const double r_bar = std::sqrt(law.area / std::numbers::pi);
  const double I = std::numbers::pi * std::pow(r_bar, 4) / 4;
  const double EI = law.normal_stiffness / law.area * I * spacing;
  const double L = bonds * spacing;
  const double expected = force * L * L * L / (3 * EI);
  return make_case("cantilever", "tip deflection (m) of 10 bonded spheres vs F L^3 / (3 E I)",
                   -sim.state().position.back()[2], expected, 0.01);
}

const std::vector<std::pair<std::string, CaseFunction>>& registry() {
  static const std::vector<std::pair<std::string, CaseFunction>> cases = {
      {"free_fall", free_fall},
      {"sphere_on_plane_nodes_250", [] { return sphere_on_plane(250, 0.02); }},
      {"sphere_on_plane_nodes_1000", [] { return sphere_on_plane(1000, 0.01); }},
      {"sphere_on_plane_nodes_4000", [] { return sphere_on_plane(4000, 0.002); }},
      {"restitution", restitution},
      {"contact_time", contact_time},
      {"energy_conservation", energy_conservation},
      {"energy_drift_order", energy_drift_order},
      {"linear_momentum", linear_momentum},
      {"angular_momentum", angular_momentum},
      {"rolling_5_7", rolling},
      {"rolling_slip_time", rolling_slip_time},
      {"dzhanibekov_flip", dzhanibekov_flip},
      {"major_axis_spin", [] { return stable_axis(2, "major_axis_spin"); }},
      {"minor_axis_spin", [] { return stable_axis(0, "minor_axis_spin"); }},
      {"bond_tension", bond_tension},
      {"bond_shear", bond_shear},
      {"bond_bending", bond_bending},
      {"cantilever", cantilever},
  };
  static const std::vector<std::pair<std::string, CaseFunction>> all = [] {
    std::vector<std::pair<std::string, CaseFunction>> out = cases;
    for (auto& entry : production_cases())
      out.push_back(std::move(entry));
    return out;
  }();
  return all;
}

}  // namespace

std::vector<std::string> verification_case_names() {
  std::vector<std::string> names;
  for (const auto& [name, f] : registry())
    names.push_back(name);
  return names;
}

VerificationCase run_verification_case(const std::string& name) {
  for (const auto& [n, f] : registry())
    if (n == name)
      return f();
  throw ParameterError("verify: no case named '" + name + "'");
}

std::vector<VerificationCase> run_verification(const std::string& filter, Progress progress) {
  std::vector<std::string> names;
  for (const auto& [name, f] : registry())
    if (filter.empty() || name.find(filter) != std::string::npos)
      names.push_back(name);
  if (names.empty())
    throw ParameterError("verify: no case matches '" + filter + "'");
  std::vector<VerificationCase> out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    progress.check_cancelled();
    progress.update(static_cast<double>(i) / static_cast<double>(names.size()), names[i]);
    out.push_back(run_verification_case(names[i]));
  }
  progress.update(1);
  return out;
}

}  // namespace burrow::dem
