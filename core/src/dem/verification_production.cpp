// Verification cases at production conditions: the default parameters' node stiffness,
// shear stiffness, friction, restitution, global damping and time step factor
// (notes/lsdem.md "Verification cases with known answers"; docs/algorithms.md
// "Verification"). Each compares one measured number with its analytic answer.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "burrow/dem/contact_damping.h"
#include "burrow/dem/shapes.h"
#include "burrow/dem/simulate_stage.h"
#include "burrow/params/parameters.h"
#include "vec_math.h"
#include "verification_scene.h"

namespace burrow::dem::detail {

namespace {

constexpr double half_side = 1e-3;  ///< m: the cubes are 2 mm wide
constexpr double g = 9.81;

/// The production contact law and damping, from the default parameters.
void use_production_laws(DemModel& model) {
  const DemParameters d;
  model.contact = contact_law(d);
  model.global_damping = d.global_damping;
  model.gravity = {0, 0, -d.gravity};
}

/// The production step for the scene's bodies: the default factor times √(m_min / kn),
/// or, for a scene whose contacts touch with more nodes than the default
/// dem.stable_contact_nodes, the step a user gets who sets it to `contact_nodes`: the
/// largest that keeps such a contact between two of the lightest grains stable
/// (DemModel::largest_stable_time_step, with a thousandth to spare).
void use_production_step(DemModel& model, std::int64_t contact_nodes = 0) {
  const DemParameters d;
  model.time_step = d.time_step_factor * model.stability_time_step();
  if (contact_nodes > d.stable_contact_nodes) {
    const double m_min = *std::min_element(model.mass.begin(), model.mass.end());
    const double limit =
        stable_contact_time_step(0.5 * m_min, model.contact.normal_stiffness,
                                 model.contact.restitution, static_cast<double>(contact_nodes));
    model.time_step = std::min(model.time_step, 0.999 * limit);
    model.contact.stable_contact_nodes = contact_nodes;
  }
}

std::string nodes_text(std::size_t per_edge) {
  return std::to_string(per_edge * per_edge);
}

/// A cube of `per_edge`² nodes a face, its bottom face `gap` above the plane z = 0.
Scene cube_over_plane(std::size_t per_edge, double gap) {
  Scene scene;
  use_production_laws(scene.model);
  scene.add(append_box(*scene.shapes, {half_side, half_side, half_side}, density, per_edge),
            {0, 0, half_side + gap});
  scene.model.walls.push_back(plane_wall({0, 0, 0}, {0, 0, 1}));
  use_production_step(scene.model, static_cast<std::int64_t>(per_edge * per_edge));
  return scene;
}

/// A cube face dropped flat on the plane without gravity or global damping, so that the
/// contact alone acts: its rebound over its approach speed, averaged over eight drops whose
/// contacts begin at evenly spaced phases of a step (where the first penetrating step
/// falls moves a coarse-step rebound either way).
double face_rebound(std::size_t per_edge) {
  const double v_in = 0.05;
  double sum = 0;
  const int drops = 8;
  for (int k = 0; k < drops; ++k) {
    Scene scene = cube_over_plane(per_edge, 0);
    scene.model.gravity = {0, 0, 0};
    scene.model.global_damping = 0;
    const double gap = v_in * scene.model.time_step * (k + 0.5) / drops;
    scene.state.position[0][2] = half_side + gap;
    scene.state.velocity[0] = {0, 0, -v_in};
    Simulation sim = scene.build();
    bool touched = false;
    for (int step = 0; step < 200000; ++step) {
      sim.step();
      if (sim.statistics().contacts > 0)
        touched = true;
      else if (touched)
        break;
    }
    sum += sim.state().velocity[0][2] / v_in;
  }
  return sum / drops;
}

VerificationCase face_restitution(std::size_t per_edge, double tolerance) {
  return make_case("face_restitution_nodes_" + nodes_text(per_edge),
                   "rebound / approach speed of a cube face of " + nodes_text(per_edge) +
                       " nodes dropped flat on a plane (mean of 8 step phases) vs e",
                   face_rebound(per_edge), DemParameters{}.restitution, tolerance);
}

/// A cube resting face-down on the plane under gravity with the production damping: its
/// penetration against m g / (N kn), every face node carrying the same share.
VerificationCase face_rest_depth(std::size_t per_edge) {
  Scene scene = cube_over_plane(per_edge, 0);
  Simulation sim = scene.build();
  sim.step(static_cast<std::int64_t>(0.1 / scene.model.time_step));  // ten damping times
  const double m = scene.model.mass[0];
  const double nodes = static_cast<double>(per_edge * per_edge);
  const double expected = m * g / (nodes * scene.model.contact.normal_stiffness);
  // The nodes are floats: the bottom face's nodes lie at their stored height, which differs
  // from −half_side by ~5·10⁻¹¹ m, a tenth of the depth measured.
  const double bottom = -static_cast<double>(scene.shapes->view(0).nodes.front()[2]);
  return make_case("face_rest_depth_nodes_" + nodes_text(per_edge),
                   "resting penetration (m) of a cube face of " + nodes_text(per_edge) +
                       " nodes on a plane vs m g / (N kn)",
                   bottom - sim.state().position[0][2], expected, 1e-3);
}

/// A cube of 25 nodes a face on a plane tilted by θ (gravity turned instead): below
/// atan μ it sticks, above it slides with g (sin θ − μ cos θ) damped by α:
/// v(t) = a/α (1 − e^(−αt)).
double incline_speed(double theta, double duration, double& expected) {
  Scene scene = cube_over_plane(5, 0);
  scene.model.gravity = {g * std::sin(theta), 0, -g * std::cos(theta)};
  // Settle first with friction high enough to hold it, so that sliding starts from rest
  // on a settled contact.
  const double mu = scene.model.contact.friction;
  DemState settled;
  {
    Scene holding = scene;
    holding.model.contact.friction = 10;
    Simulation sim = holding.build();
    sim.step(static_cast<std::int64_t>(0.05 / holding.model.time_step));
    settled = sim.state();
  }
  settled.velocity[0] = settled.angular_velocity[0] = Vec3{0, 0, 0};
  settled.synchronised = true;
  Simulation sim(scene.model, settled);
  const auto steps = static_cast<std::int64_t>(duration / scene.model.time_step);
  sim.step(steps);
  const double t = static_cast<double>(steps) * scene.model.time_step;
  const double a = g * (std::sin(theta) - mu * std::cos(theta));
  const double alpha = scene.model.global_damping;
  expected = a > 0 ? a / alpha * (1 - std::exp(-alpha * t)) : 0;
  // The half-step velocity at t − dt/2: its offset from v(t) is a dt / 2, within the
  // tolerance by four orders.
  return sim.state().velocity[0][0];
}

VerificationCase incline_slide() {
  const double theta = std::atan(DemParameters{}.friction) + 10 * std::numbers::pi / 180;
  double expected = 0;
  const double v = incline_speed(theta, 0.03, expected);
  return make_case("incline_slides_above_atan_mu",
                   "speed (m/s) of a cube sliding down a plane 10 deg steeper than atan mu vs "
                   "g (sin - mu cos) (1 - exp(-alpha t)) / alpha",
                   v, expected, 2e-4);
}

VerificationCase incline_stick() {
  const double theta = 0.8 * std::atan(DemParameters{}.friction);
  double expected = 0;
  const double v = incline_speed(theta, 0.03, expected);
  // Stuck: the speed against what it would reach sliding without friction.
  const double free = g * std::sin(theta) / 100 * (1 - std::exp(-100 * 0.03));
  return make_case("incline_sticks_below_atan_mu",
                   "1 + speed of a cube on a plane at 0.8 atan mu, relative to its frictionless "
                   "speed (sticks: 1)",
                   1 + std::abs(v) / free, 1, 1e-3);
}

/// A sphere resting in the paper's frustum, on its conical side only: centre height
/// z = (R / cos β − R0) / tan β above the bottom, and the wall carries its weight.
struct FrustumRest {
  double height, expected_height, vertical_force, weight;
};

FrustumRest frustum_rest() {
  Scene scene;
  use_production_laws(scene.model);
  const double R0 = 0.5e-3, beta = 30 * std::numbers::pi / 180, height = 5e-3;
  scene.model.walls.push_back(
      frustum_side_wall({0, 0, 0}, R0, R0 + height * std::tan(beta), height));
  const double expected = (radius / std::cos(beta) - R0) / std::tan(beta);
  scene.add(append_sphere(*scene.shapes, radius, density, fibonacci_directions(1000)),
            {0, 0, expected + 2e-5});
  use_production_step(scene.model);
  Simulation sim = scene.build();
  sim.step(static_cast<std::int64_t>(0.1 / scene.model.time_step));
  const SimulationFrame f = sim.frame(0);
  double vertical = 0;
  for (const ContactRecord& c : f.contacts)
    vertical += c.force[2];
  return {sim.state().position[0][2], expected, vertical, scene.model.mass[0] * g};
}

VerificationCase frustum_height() {
  const FrustumRest r = frustum_rest();
  return make_case("sphere_rests_in_frustum_height",
                   "centre height (m) of a sphere resting on the frustum's side (beta 30 deg) vs "
                   "(R / cos beta - R0) / tan beta",
                   r.height, r.expected_height, 1e-4);
}

VerificationCase frustum_force() {
  const FrustumRest r = frustum_rest();
  return make_case("sphere_rests_in_frustum_vertical_force",
                   "vertical force (N) of the frustum's side on a resting sphere vs m g",
                   r.vertical_force, r.weight, 1e-3);
}

/// Free fall with the global damping: the leapfrog's fixed point v = dt g / (α dt) is the
/// continuum's terminal speed g / α exactly.
VerificationCase terminal_speed() {
  Scene scene;
  use_production_laws(scene.model);
  scene.add(append_sphere(*scene.shapes, radius, density, fibonacci_directions(100)), {0, 0, 0});
  use_production_step(scene.model);
  Simulation sim = scene.build();
  sim.step(static_cast<std::int64_t>(0.5 / scene.model.time_step));  // fifty damping times
  return make_case("damped_free_fall_terminal_speed",
                   "speed (m/s) of a grain falling with global damping alpha vs g / alpha",
                   -sim.state().velocity[0][2], g / scene.model.global_damping, 1e-9);
}

/// Two spheres of 500 nodes meeting obliquely, no dashpot, friction or global damping: the
/// kinetic energy after the contact over before. The force kn φ n of a trilinear level set
/// is not exactly a gradient, so the level set's own error is the tolerance: 4·10⁻⁴ one
/// way, 5.6·10⁻³ both ways (the default) at 20 cells per radius.
VerificationCase collision_energy() {
  Scene scene;
  use_production_laws(scene.model);
  scene.model.contact.restitution = 1;
  scene.model.contact.friction = 0;
  scene.model.global_damping = 0;
  scene.model.gravity = {0, 0, 0};
  const auto shape = append_sphere(*scene.shapes, radius, density, fibonacci_directions(500), 20);
  scene.add(shape, {0, 0, 0});
  scene.add(shape, {2 * radius + 1e-6, 0.2 * radius, 0});
  scene.state.velocity[0] = {0.05, 0, 0};
  scene.state.velocity[1] = {-0.05, 0, 0};
  use_production_step(scene.model);
  Simulation sim = scene.build();
  const auto kinetic = [&] {
    double e = 0;
    for (std::size_t i = 0; i < 2; ++i) {
      const Vec3& I = scene.model.principal_inertia[i];
      const Vec3& w = sim.state().angular_velocity[i];
      e +=
          0.5 * scene.model.mass[i] * norm2(sim.state().velocity[i]) + 0.5 * dot(hadamard(I, w), w);
    }
    return e;
  };
  const double before = kinetic();
  bool touched = false;
  for (int step = 0; step < 200000; ++step) {
    sim.step();
    if (sim.statistics().contacts > 0)
      touched = true;
    else if (touched)
      break;
  }
  return make_case("undamped_grain_collision_energy",
                   "kinetic energy after / before an oblique collision of two 500-node spheres "
                   "without dashpot or friction (elastic: 1)",
                   kinetic() / before, 1, 1e-2);
}

/// A torque-free body with principal moments 1 : 2 : 3 tumbling about no principal axis:
/// its angular momentum in the world frame, R I ω, stays put over many turns, which checks
/// the quaternion update with Euler's equations.
VerificationCase world_spin() {
  Scene scene;
  scene.add(append_sphere(*scene.shapes, radius, density, fibonacci_directions(10)), {0, 0, 0});
  scene.model.principal_inertia[0] = {1e-10, 2e-10, 3e-10};
  scene.model.contact.normal_stiffness = 1e-3;  // no contacts; only the step limit reads it
  scene.model.gravity = {0, 0, 0};
  scene.state.angular_velocity[0] = {3, 5, 7};
  scene.state.orientation[0] = normalised({0.8, 0.2, -0.3, 0.4});
  scene.model.time_step = 1e-4;  // |ω| dt ≈ 9·10⁻⁴ rad a step
  Simulation sim = scene.build();
  // ω is a half-step value and the orientation a whole-step one: L is taken with the
  // orientation turned back half a step, to the time of ω (taken at the whole step, it would
  // differ by |ω| dt / 2, first order).
  const double dt = scene.model.time_step;
  const auto momentum = [&] {
    const Vec3& w = sim.state().angular_velocity[0];
    const Quat half_back =
        quat_multiply(sim.state().orientation[0], rotation_quaternion(-0.5 * dt * w));
    return mul(rotation_matrix(half_back), hadamard(scene.model.principal_inertia[0], w));
  };
  sim.step(1);  // the half kick: from here on ω is a half-step value
  const Vec3 l0 = momentum();
  double worst = 0;
  for (int k = 0; k < 100000; ++k) {  // 10 s: about 14 turns
    sim.step();
    if (k % 100 == 0)
      worst = std::max(worst, norm(momentum() - l0) / norm(l0));
  }
  return make_case("tumbling_world_angular_momentum",
                   "1 + largest relative change of the world-frame angular momentum of a body "
                   "tumbling about no principal axis over 14 turns (second order: 1.4e-7 at "
                   "this step, 3.5e-8 at half of it)",
                   1 + worst, 1, 1e-6);
}

/// Two bonded spheres, the first clamped, the second moved kinematically by a known
/// displacement or rotation well before breakage: the bond's load over it against its
/// stiffness (k̄n A, k̄s A, k̄n I, k̄s J).
enum class BondMode { tension, shear, bending, torsion };

VerificationCase bond_stiffness(BondMode mode) {
  Scene scene = bonded_pair(0.8e4, 1e3, 1e3);  // strengths far away
  const BondLaw& law = scene.model.bonds;
  const double gap = bonded_pair_gap;
  const double r_bar = std::sqrt(law.area / std::numbers::pi);
  const double I = std::numbers::pi * std::pow(r_bar, 4) / 4, J = 2 * I;
  const Vec3 center{radius + gap / 2, 0, 0};
  const double speed = 1e-4, spin = 1e-2;  // m/s, rad/s
  double stiffness = 0;
  std::string name, what;
  switch (mode) {
    case BondMode::tension:
      scene.state.velocity[1] = {speed, 0, 0};
      stiffness = law.normal_stiffness;
      name = "bond_tension_stiffness";
      what = "tension / opening (N/m) of a bond vs kn_bar A";
      break;
    case BondMode::shear:
      scene.state.velocity[1] = {0, speed, 0};
      stiffness = law.shear_stiffness;
      name = "bond_shear_stiffness";
      what = "shear force / sliding (N/m) of a bond vs ks_bar A";
      break;
    case BondMode::bending: {
      const Vec3 w{0, 0, spin};  // about the bond centre
      scene.state.angular_velocity[1] = w;
      scene.state.velocity[1] = cross(w, scene.state.position[1] - center);
      stiffness = law.normal_stiffness / law.area * I;
      name = "bond_bending_stiffness";
      what = "bending moment / rotation (N m/rad) of a bond vs kn_bar I";
      break;
    }
    case BondMode::torsion:
      scene.state.angular_velocity[1] = {spin, 0, 0};
      stiffness = law.shear_stiffness / law.area * J;
      name = "bond_torsion_stiffness";
      what = "twisting moment / rotation (N m/rad) of a bond vs ks_bar J";
      break;
  }
  Simulation sim = scene.build();
  const std::int64_t steps = 1000;
  sim.step(steps);
  const double t = static_cast<double>(steps) * scene.model.time_step;
  const BondRecord& b = sim.frame(0).bonds.at(0);
  double load = 0, motion = 0;
  switch (mode) {
    case BondMode::tension:
      load = -b.normal_force[0];
      motion = speed * t;
      break;
    case BondMode::shear:
      load = -b.shear_force[1];
      motion = speed * t;
      break;
    case BondMode::bending:
      load = -b.moment[2];
      motion = spin * t;
      break;
    case BondMode::torsion:
      load = -b.moment[0];
      motion = spin * t;
      break;
  }
  return make_case(name, what, load / motion, stiffness, 1e-9);
}

/// A bond made between two grains at rest carries nothing: no force, no motion.
VerificationCase bond_at_creation() {
  Scene scene;
  use_production_laws(scene.model);
  scene.model.gravity = {0, 0, 0};
  const auto shape = append_sphere(*scene.shapes, radius, density, fibonacci_directions(500), 20);
  scene.add(shape, {0, 0, 0});
  scene.add(shape, {2 * radius + 0.1e-3, 0.3e-3, 0.1e-3});
  BondLaw& law = scene.model.bonds;
  law.enabled = true;
  law.normal_stiffness = 1e4;
  law.shear_stiffness = 0.8e4;
  law.area = 1e-6;
  law.normal_strength = law.shear_strength = 1e-3;
  law.gap = 0.28e-3;
  use_production_step(scene.model);
  Simulation sim = scene.build();
  sim.step(1000);
  const SimulationFrame f = sim.frame(0);
  double load = 0;
  for (const BondRecord& b : f.bonds)
    load = std::max({load, norm(b.normal_force) + norm(b.shear_force), norm(b.moment) / radius});
  const double moved = norm(sim.state().position[1] - scene.state.position[1]);
  return make_case("bond_creation_exerts_no_force",
                   "1 + (largest bond load / strength + displacement / radius) after 1000 steps "
                   "of two grains bonded at rest (none: 1)",
                   1 + (f.bonds.empty() ? 1.0 : load / law.normal_strength + moved / radius), 1,
                   1e-12);
}

/// A clamped chain of N bonded spheres loaded at its tip, with the paper's k̄s = 0.8 k̄n:
/// the exact discrete static deflection. Bond j (j = 1…N from the clamp) sits at (j − ½)ℓ
/// and carries M = F ℓ (N − j + ½); it turns by M / kθ (kθ = k̄n I) and the tip moves by
/// that times ℓ (N − j + ½); each bond also shears by F / (k̄s A):
///   δ = F ℓ² / kθ · (N³/3 − N/12) + N F / (k̄s A).
VerificationCase cantilever_discrete() {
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
  law.shear_stiffness = 0.8 * law.normal_stiffness;
  law.area = 1e-6;
  law.normal_strength = law.shear_strength = 1e3;  // never breaks here
  law.gap = 0.28e-3;
  law.creation_interval_steps = 1000000000;
  scene.model.gravity = {0, 0, 0};
  scene.model.global_damping = 80;  // about critical for the first bending mode
  scene.model.time_step = 1e-6;
  const double force = 1e-6;  // N, down, at the tip: a deflection of 10⁻⁴ of the length
  scene.state.external_force.back() = {0, 0, -force};
  Simulation sim = scene.build();
  sim.step(600000);
  const double r_bar = std::sqrt(law.area / std::numbers::pi);
  const double I = std::numbers::pi * std::pow(r_bar, 4) / 4;
  const double k_theta = law.normal_stiffness / law.area * I;
  const double n = bonds;
  const double expected = force * spacing * spacing / k_theta * (n * n * n / 3 - n / 12) +
                          n * force / law.shear_stiffness;
  return make_case("cantilever_exact_discrete",
                   "tip deflection (m) of 10 bonded spheres (ks_bar = 0.8 kn_bar) vs "
                   "F l^2 / k_theta (N^3/3 - N/12) + N F / (ks_bar A)",
                   -sim.state().position.back()[2], expected, 1e-4);
}

/// A small cube lying flat across the 90° edge of a fixed large cube, tested both ways: it
/// rests on the edge (its bottom a nanometre-scale depth below the edge), where tested one
/// way only it sinks between its own nodes.
VerificationCase edge_on_face() {
  Scene scene;
  use_production_laws(scene.model);
  scene.model.contact.both_ways = true;  // the default; said here because the case is about it
  const double big = 3e-3;
  const auto large = append_box(*scene.shapes, {big, big, big}, density, 13);
  const auto small = append_box(*scene.shapes, {half_side, half_side, half_side}, density, 4);
  // The large cube turned 45° about x: its top edge along x at z = big √2.
  const double edge_z = big * std::numbers::sqrt2;
  const std::uint32_t base = scene.add(large, {0, 0, 0}, true);
  const double s = std::sin(std::numbers::pi / 8), c = std::cos(std::numbers::pi / 8);
  scene.state.orientation[base] = {c, s, 0, 0};
  // The small cube's nodes are 2/3 mm apart, their rows at ±1/3 mm either side of the
  // edge's line: tested one way only, the edge sinks half a spacing between two rows.
  scene.add(small, {0, 0, edge_z + half_side});
  use_production_step(scene.model);
  Simulation sim = scene.build();
  sim.step(static_cast<std::int64_t>(0.05 / scene.model.time_step));
  const double spacing = 2 * half_side / 3;
  const double sink = edge_z - (sim.state().position[1][2] - half_side);
  return make_case("edge_on_face_both_ways",
                   "1 + how far a cube's face sinks onto a 90 deg edge, in node spacings, with "
                   "both-way node tests (rests on it: 1)",
                   1 + sink / spacing, 1, 0.01);
}

}  // namespace

std::vector<std::pair<std::string, CaseFunction>> production_cases() {
  return {
      {"face_restitution_nodes_9", [] { return face_restitution(3, 0.1); }},
      {"face_restitution_nodes_25", [] { return face_restitution(5, 0.1); }},
      {"face_restitution_nodes_100", [] { return face_restitution(10, 0.1); }},
      {"face_rest_depth_nodes_9", [] { return face_rest_depth(3); }},
      {"face_rest_depth_nodes_25", [] { return face_rest_depth(5); }},
      {"face_rest_depth_nodes_100", [] { return face_rest_depth(10); }},
      {"edge_on_face_both_ways", edge_on_face},
      {"incline_sticks_below_atan_mu", incline_stick},
      {"incline_slides_above_atan_mu", incline_slide},
      {"sphere_rests_in_frustum_height", frustum_height},
      {"sphere_rests_in_frustum_vertical_force", frustum_force},
      {"damped_free_fall_terminal_speed", terminal_speed},
      {"undamped_grain_collision_energy", collision_energy},
      {"tumbling_world_angular_momentum", world_spin},
      {"bond_tension_stiffness", [] { return bond_stiffness(BondMode::tension); }},
      {"bond_shear_stiffness", [] { return bond_stiffness(BondMode::shear); }},
      {"bond_bending_stiffness", [] { return bond_stiffness(BondMode::bending); }},
      {"bond_torsion_stiffness", [] { return bond_stiffness(BondMode::torsion); }},
      {"bond_creation_exerts_no_force", bond_at_creation},
      {"cantilever_exact_discrete", cantilever_discrete},
  };
}

}  // namespace burrow::dem::detail
