// The step loop and time integration of the LS-DEM engine.

#include "burrow/dem/simulation.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cmath>

#include "burrow/dem/contact_damping.h"
#include "burrow/error.h"
#include "engine.h"
#include "parallel.h"

namespace burrow::dem {

using namespace detail;

void Simulation::Impl::resolve_shapes() {
  const AvatarSet& set = *model.shapes;
  shapes.resize(set.size());
  std::vector<std::size_t> lanes_at(set.size());
  std::size_t lanes = 0;
  for (std::size_t a = 0; a < set.size(); ++a) {
    lanes_at[a] = lanes;
    lanes += 3 * ((set.view(a).nodes.size() + 3) / 4 * 4);
  }
  node_lanes.assign(lanes, 0.0f);
  for (std::size_t a = 0; a < set.size(); ++a) {
    const AvatarView v = set.view(a);
    ShapeRef& s = shapes[a];
    s.phi = v.phi.data();
    s.nx = v.grid_dims[0];
    s.ny = v.grid_dims[1];
    s.nz = v.grid_dims[2];
    s.spacing = v.grid_spacing;
    s.inv_spacing = 1 / v.grid_spacing;
    s.origin = v.grid_origin;
    s.nodes = v.nodes.data();
    s.node_count = static_cast<std::uint32_t>(v.nodes.size());
    s.lane_count = (s.node_count + 3) / 4 * 4;
    float* lane = node_lanes.data() + lanes_at[a];
    for (std::uint32_t k = 0; k < s.node_count; ++k)
      for (std::uint32_t d = 0; d < 3; ++d)
        lane[d * s.lane_count + k] = v.nodes[k][d];
    s.node_lanes = lane;
    double reach2 = 0;
    for (const auto& node : v.nodes)
      reach2 = std::max(reach2, norm2(Vec3{node[0], node[1], node[2]}));
    s.node_reach = std::sqrt(reach2) * (1 + 1e-12);
  }
  // In a cell, each component of the trilinear gradient is a weighted mean of the four
  // differences along that axis, so the cell's largest differences bound it; the largest
  // such bound over the cells holds along any segment in the grid.
  parallel::for_each(std::size_t{0}, shapes.size(), [&](std::size_t a) {
    ShapeRef& s = shapes[a];
    const std::int64_t sy = s.nx, sz = s.nx * s.ny;
    float worst2 = 0;
    for (std::int64_t k = 0; k + 1 < s.nz; ++k)
      for (std::int64_t j = 0; j + 1 < s.ny; ++j) {
        const float* c = s.phi + sy * j + sz * k;
        for (std::int64_t i = 0; i + 1 < s.nx; ++i, ++c) {
          const float c000 = c[0], c100 = c[1], c010 = c[sy], c110 = c[sy + 1];
          const float c001 = c[sz], c101 = c[sz + 1], c011 = c[sz + sy], c111 = c[sz + sy + 1];
          const float gx = std::max(std::max(std::abs(c100 - c000), std::abs(c110 - c010)),
                                    std::max(std::abs(c101 - c001), std::abs(c111 - c011)));
          const float gy = std::max(std::max(std::abs(c010 - c000), std::abs(c110 - c100)),
                                    std::max(std::abs(c011 - c001), std::abs(c111 - c101)));
          const float gz = std::max(std::max(std::abs(c001 - c000), std::abs(c101 - c100)),
                                    std::max(std::abs(c011 - c010), std::abs(c111 - c110)));
          worst2 = std::max(worst2, gx * gx + gy * gy + gz * gz);
        }
      }
    // Float differences are exact to a few ulps; the margin covers them.
    s.phi_lipschitz = std::sqrt(static_cast<double>(worst2)) * s.inv_spacing * (1 + 1e-5);
  });
  const double zeta = damping_ratio_for_restitution(model.contact.restitution);
  normal_damping_factor = 2 * zeta;
  dashpot_limit = dashpot_stability_limit(zeta);
}

void Simulation::Impl::precompute_kinematics() {
  parallel::for_each(tbb::blocked_range<std::size_t>(0, model.size(), 1024), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      rotation[i] = rotation_matrix(state.orientation[i]);
      omega_world[i] = mul(rotation[i], state.angular_velocity[i]);
    }
  });
}

void Simulation::Impl::sum_body_forces() {
  parallel::for_each(tbb::blocked_range<std::size_t>(0, model.size(), 256), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      if (!state.alive[i]) {
        net_force[i] = net_torque[i] = Vec3{0, 0, 0};
        continue;
      }
      // Sum this body's pair, wall and bond results in list order: fixed, so deterministic.
      Vec3 force{}, torque{};
      for (std::uint32_t k = body_pairs.offset[i]; k < body_pairs.offset[i + 1]; ++k) {
        const std::uint32_t e = body_pairs.entry[k];
        const PairResult& p = pair_results[e >> 1];
        if (e & 1u) {
          force -= p.force_on_a;
          torque += p.torque_on_b;
        } else {
          force += p.force_on_a;
          torque += p.torque_on_a;
        }
      }
      for (std::uint32_t k = body_walls.offset[i]; k < body_walls.offset[i + 1]; ++k) {
        const WallResult& w = wall_results[body_walls.entry[k] >> 1];
        force += w.force;
        torque += w.torque;
      }
      for (std::uint32_t k = body_bonds.offset[i]; k < body_bonds.offset[i + 1]; ++k) {
        const std::uint32_t e = body_bonds.entry[k];
        const BondResult& b = bond_results[e >> 1];
        if (e & 1u) {
          force += b.force_on_b;
          torque += b.torque_on_b;
        } else {
          force -= b.force_on_b;
          torque += b.torque_on_a;
        }
      }
      net_force[i] = force;
      net_torque[i] = torque;
    }
  });
}

void Simulation::Impl::fire_mix(double& keep, double& steer) {
  const FireLaw& fire = model.fire;
  fire_power.resize(model.size());
  fire_speed2.resize(model.size());
  fire_force2.resize(model.size());
  parallel::for_each(tbb::blocked_range<std::size_t>(0, model.size(), 256), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      fire_power[i] = fire_speed2[i] = fire_force2[i] = 0;
      if (!state.alive[i] || model.fixed[i] || state.sleep[i] != 0)
        continue;
      const double m = model.mass[i];
      const Vec3& I = model.principal_inertia[i];
      const Vec3 total = net_force[i] + m * model.gravity + state.external_force[i];
      const Vec3 T = mul_transposed(rotation[i], net_torque[i]);
      const Vec3& v = state.velocity[i];
      const Vec3& w = state.angular_velocity[i];
      fire_power[i] = dot(total, v) + dot(T, w);
      fire_speed2[i] = m * norm2(v) + dot(hadamard(I, w), w);
      fire_force2[i] = norm2(total) / m;
      for (int d = 0; d < 3; ++d)
        fire_force2[i] += T[d] * T[d] / I[d];
    }
  });
  // Summed in body order: the same on any number of threads.
  double power = 0, speed2 = 0, force2 = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    power += fire_power[i];
    speed2 += fire_speed2[i];
    force2 += fire_force2[i];
  }
  if (power > 0) {
    keep = 1 - fire_mixing;
    steer = force2 > 0 ? fire_mixing * std::sqrt(speed2 / force2) : 0;
    if (++fire_positive_steps > fire.delay_steps) {
      fire_mixing *= fire.mixing_decay;
      fire_step = std::min(fire_step * fire.step_growth, model.time_step);
    }
  } else {
    keep = steer = 0;
    fire_mixing = fire.mixing_start;
    fire_positive_steps = 0;
    fire_step = std::max(fire_step * fire.step_shrink, fire.min_step_fraction * model.time_step);
  }
}

void Simulation::Impl::integrate() {
  sum_body_forces();
  const bool relaxing = fire_active;
  double keep = 1, steer = 0;
  if (relaxing)
    fire_mix(keep, steer);  // sets this step's size
  const double dt = step_size();
  // FIRE replaces the global damping: it stops the motion itself when the power turns.
  const double damping = relaxing ? 0.0 : model.global_damping;
  const double a = 0.5 * damping * dt;
  const bool first = state.synchronised;
  const SleepLaw& sleep = model.sleep;
  const bool sleeping = sleep.velocity > 0;
  const double sleep_speed2 = sleep.velocity * sleep.velocity;
  const double calm_force = sleep.sleep_ratio * mean_contact_force;
  const double wake_force = sleep.wake_ratio * mean_contact_force;
  parallel::for_each(tbb::blocked_range<std::size_t>(0, model.size(), 256), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      body_translational[i] = body_rotational[i] = body_gravitational[i] = 0;
      if (!state.alive[i])
        continue;
      const Vec3 force = net_force[i];
      const Vec3 torque = net_torque[i];
      const double m = model.mass[i];
      body_gravitational[i] = -m * dot(model.gravity, state.position[i]);
      if (model.fixed[i]) {
        // A fixed body is kinematic: it keeps the velocities it was given.
        state.position[i] += dt * state.velocity[i];
        state.orientation[i] = normalised(quat_multiply(
            state.orientation[i], rotation_quaternion(dt * state.angular_velocity[i])));
        continue;
      }
      const Vec3 total = force + m * model.gravity + state.external_force[i];
      if (sleeping) {
        // Asleep: not integrated, until what its contacts carry no longer balances it.
        const double unbalanced2 = norm2(total);
        if (state.sleep[i] != 0) {
          if (unbalanced2 <= wake_force * wake_force) {
            state.sleep[i] = 2;  // its contacts were computed at rest this step
            continue;
          }
          state.sleep[i] = 0;
          state.calm_steps[i] = 0;
        }
        state.calm_steps[i] = unbalanced2 < calm_force * calm_force ? state.calm_steps[i] + 1 : 0;
      }
      const Vec3& I = model.principal_inertia[i];
      const Vec3 T = mul_transposed(rotation[i], torque);  // principal frame
      if (relaxing) {
        state.velocity[i] = keep * state.velocity[i] + (steer / m) * total;
        for (int d = 0; d < 3; ++d)
          state.angular_velocity[i][d] = keep * state.angular_velocity[i][d] + steer * T[d] / I[d];
      }
      // Translation, the Caltech leapfrog: v ← [(1 − α dt/2) v + dt F/m] / (1 + α dt/2).
      const Vec3 u_old = state.velocity[i];
      Vec3 u_new;
      if (first)
        u_new = u_old + (0.5 * dt) * ((1 / m) * total - damping * u_old);
      else
        u_new = (1 / (1 + a)) * ((1 - a) * u_old + (dt / m) * total);
      const Vec3 v_now = first ? u_old : 0.5 * (u_old + u_new);
      body_translational[i] = 0.5 * m * norm2(v_now);
      state.velocity[i] = u_new;
      state.position[i] += dt * u_new;
      // Rotation in the principal frame: I ω̇ = T − ω × Iω − α I ω at the midpoint, by
      // fixed-point iteration; the quaternion follows with the half-step ω.
      const Vec3 w_old = state.angular_velocity[i];
      Vec3 w_new = w_old, w_mid = w_old;
      if (first) {
        const Vec3 gyro = cross(w_old, hadamard(I, w_old));
        for (int d = 0; d < 3; ++d)
          w_new[d] = w_old[d] + 0.5 * dt * ((T[d] - gyro[d]) / I[d] - damping * w_old[d]);
      } else {
        for (int iteration = 0; iteration < 30; ++iteration) {
          w_mid = 0.5 * (w_old + w_new);
          const Vec3 gyro = cross(w_mid, hadamard(I, w_mid));
          Vec3 next;
          for (int d = 0; d < 3; ++d)
            next[d] = ((1 - a) * w_old[d] + dt * (T[d] - gyro[d]) / I[d]) / (1 + a);
          const double change = norm2(next - w_new);
          w_new = next;
          if (change <= 1e-30 * (norm2(w_new) + 1e-300))
            break;
        }
        w_mid = 0.5 * (w_old + w_new);
      }
      body_rotational[i] = 0.5 * dot(hadamard(I, w_mid), w_mid);
      state.angular_velocity[i] = w_new;
      state.orientation[i] =
          normalised(quat_multiply(state.orientation[i], rotation_quaternion(dt * w_new)));
      if (sleeping && state.calm_steps[i] > 0) {
        const double radius = model.bounding_radius[i];
        if (norm2(u_new) > sleep_speed2 || norm2(w_new) * radius * radius > sleep_speed2) {
          state.calm_steps[i] = 0;
        } else if (state.calm_steps[i] >= sleep.calm_steps) {
          state.sleep[i] = 1;
          state.calm_steps[i] = 0;
          state.velocity[i] = state.angular_velocity[i] = Vec3{0, 0, 0};
        }
      }
    }
  });
}

void Simulation::Impl::sum_step_statistics() {
  Energies e;
  for (std::size_t i = 0; i < model.size(); ++i) {
    e.translational += body_translational[i];
    e.rotational += body_rotational[i];
    e.gravitational += body_gravitational[i];
  }
  StepStatistics& s = statistics;
  s.candidate_pairs = pairs.size() + wall_pairs.size();
  s.contacts = s.node_contacts = 0;
  s.node_tests = 0;
  s.node_list_rebuilds = 0;
  s.listed_nodes = 0;
  s.largest_contact_nodes = 0;
  s.contact_step_ratio = 0;
  s.deepest_overlap = 0;
  double contact_force_sum = 0;
  for (std::size_t k = 0; k < pair_results.size(); ++k) {
    const PairResult& p = pair_results[k];
    s.deepest_overlap = std::max(s.deepest_overlap, p.deepest);
    if (p.deepest > s.window_deepest_overlap) {
      s.window_deepest_overlap = p.deepest;
      s.deepest_overlap_first = pairs[k].a;
      s.deepest_overlap_second = pairs[k].b;
    }
    s.largest_contact_nodes = std::max<std::size_t>(s.largest_contact_nodes, p.nodes);
    s.contact_step_ratio = std::max(s.contact_step_ratio, p.step_ratio);
    e.elastic += p.elastic;
    s.node_tests += p.tests;
    s.node_list_rebuilds += p.list_rebuilt ? 1 : 0;
    s.listed_nodes += p.listed_nodes;
    if (p.nodes == 0)
      continue;
    ++s.contacts;
    s.node_contacts += p.nodes;
    contact_force_sum += norm(p.force_on_a);
  }
  for (std::size_t k = 0; k < wall_results.size(); ++k) {
    const WallResult& w = wall_results[k];
    s.deepest_overlap = std::max(s.deepest_overlap, w.deepest);
    if (w.deepest > s.window_deepest_overlap) {
      s.window_deepest_overlap = w.deepest;
      s.deepest_overlap_first = wall_pairs[k].body;
      s.deepest_overlap_second = StepStatistics::no_body;
    }
    s.largest_contact_nodes = std::max<std::size_t>(s.largest_contact_nodes, w.nodes);
    s.contact_step_ratio = std::max(s.contact_step_ratio, w.step_ratio);
    e.elastic += w.elastic;
    if (w.nodes == 0)
      continue;
    ++s.contacts;
    s.node_contacts += w.nodes;
    contact_force_sum += norm(w.force);
  }
  s.intact_bonds = s.broken_bonds = 0;
  for (std::size_t b = 0; b < bonds.size(); ++b) {
    if (bonds[b].intact) {
      ++s.intact_bonds;
      e.elastic += bond_results[b].elastic;
    } else {
      ++s.broken_bonds;
    }
  }
  double worst = 0, weight_sum = 0, window_worst2 = 0;
  std::size_t moving = 0;
  s.sleeping_bodies = 0;
  s.non_finite_body = StepStatistics::no_body;
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (!state.alive[i])
      continue;
    if (s.non_finite_body == StepStatistics::no_body) {
      double sum = 0;  // NaN or ±inf in any component makes the sum non-finite
      for (int d = 0; d < 3; ++d)
        sum += state.position[i][d] + state.velocity[i][d] + state.angular_velocity[i][d];
      for (int d = 0; d < 4; ++d)
        sum += state.orientation[i][d];
      if (!std::isfinite(sum))
        s.non_finite_body = static_cast<std::uint32_t>(i);
    }
    if (model.fixed[i])
      continue;
    s.sleeping_bodies += state.sleep[i] != 0 ? 1 : 0;
    const Vec3 weight = model.mass[i] * model.gravity;
    const Vec3 unbalanced = net_force[i] + weight + state.external_force[i];
    worst = std::max(worst, norm(unbalanced));
    window_unbalanced[i] += unbalanced;
    window_worst2 = std::max(window_worst2, norm2(window_unbalanced[i]));
    weight_sum += norm(weight);
    ++moving;
  }
  // Relative to the mean contact force; with no contacts, to the mean weight.
  const double reference = s.contacts > 0 ? contact_force_sum / static_cast<double>(s.contacts)
                           : moving > 0   ? weight_sum / static_cast<double>(moving)
                                          : 1;
  s.unbalanced_force_ratio = reference > 0 ? worst / reference : 0;
  // Both sums run over the same steps, so their ratio is the ratio of the means.
  window_contact_force += reference;
  s.window_unbalanced_force_ratio =
      window_contact_force > 0 ? std::sqrt(window_worst2) / window_contact_force : 0;
  mean_contact_force = s.contacts > 0 ? contact_force_sum / static_cast<double>(s.contacts) : 0;
  energies = e;
}

void Simulation::Impl::one_step() {
  if (rebuild_needed || moved_past_skin())
    rebuild_candidates();
  precompute_kinematics();
  compute_pair_contacts();
  compute_wall_contacts();
  if (model.bonds.enabled) {
    if (state.step % model.bonds.creation_interval_steps == 0)
      create_bonds();
    update_bonds();
  }
  integrate();
  sum_step_statistics();
  state.synchronised = false;
  ++state.step;
  state.time += step_size();
}

Simulation::Simulation(DemModel model, DemState initial) : impl_(std::make_unique<Impl>()) {
  model.validate();
  if (initial.size() != model.size())
    throw ParameterError("simulation: the state has " + std::to_string(initial.size()) +
                         " bodies; the model has " + std::to_string(model.size()));
  Impl& s = *impl_;
  s.model = std::move(model);
  s.state = std::move(initial);
  const std::size_t n = s.model.size();
  s.resolve_shapes();
  s.rotation.resize(n);
  s.omega_world.resize(n);
  s.net_force.assign(n, Vec3{0, 0, 0});
  s.net_torque.assign(n, Vec3{0, 0, 0});
  s.body_translational.assign(n, 0);
  s.body_rotational.assign(n, 0);
  s.body_gravitational.assign(n, 0);
  s.window_unbalanced.assign(n, Vec3{0, 0, 0});
  s.state.sleep.resize(n, 0);  // a state built by hand may leave these out
  s.state.calm_steps.resize(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (s.model.fixed[i] || s.model.sleep.velocity <= 0)
      s.state.sleep[i] = 0;
  s.reference_position = s.state.position;
  s.fire_active = s.model.fire.enabled;
  s.fire_mixing = s.model.fire.mixing_start;
  s.fire_step = s.model.time_step;
  s.rebuild_bond_lists();
}

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

void Simulation::step(std::int64_t steps) {
  for (std::int64_t k = 0; k < steps; ++k)
    impl_->one_step();
}

void Simulation::remove_bodies(std::span<const std::uint32_t> bodies) {
  Impl& s = *impl_;
  for (std::uint32_t b : bodies) {
    assert(b < s.model.size());
    s.state.alive[b] = 0;
    s.state.sleep[b] = 0;
    s.state.velocity[b] = s.state.angular_velocity[b] = Vec3{0, 0, 0};
  }
  std::erase_if(s.bonds,
                [&](const Bond& bond) { return !s.state.alive[bond.a] || !s.state.alive[bond.b]; });
  s.rebuild_bond_lists();
  s.rebuild_needed = true;
}

void Simulation::set_fire_active(bool active) {
  Impl& s = *impl_;
  if (active && !s.model.fire.enabled)
    throw ParameterError("simulation: FIRE relaxation asked for on a model without a FIRE law");
  s.fire_active = active;
  // A fresh start either way: the damped dynamics take the model's step, FIRE starts anew.
  s.fire_mixing = s.model.fire.mixing_start;
  s.fire_step = s.model.time_step;
  s.fire_positive_steps = 0;
}

bool Simulation::fire_active() const {
  return impl_->fire_active;
}

double Simulation::step_size() const {
  return impl_->step_size();
}

void Simulation::restart_force_window() {
  Impl& s = *impl_;
  std::fill(s.window_unbalanced.begin(), s.window_unbalanced.end(), Vec3{0, 0, 0});
  s.window_contact_force = 0;
  s.statistics.window_deepest_overlap = 0;
  s.statistics.deepest_overlap_first = s.statistics.deepest_overlap_second =
      StepStatistics::no_body;
}

const DemModel& Simulation::model() const {
  return impl_->model;
}
const DemState& Simulation::state() const {
  return impl_->state;
}
const Energies& Simulation::energies() const {
  return impl_->energies;
}
const StepStatistics& Simulation::statistics() const {
  return impl_->statistics;
}
std::span<const Vec3> Simulation::contact_forces() const {
  return impl_->net_force;
}

SimulationFrame Simulation::frame(std::int32_t frame_index) const {
  const Impl& s = *impl_;
  SimulationFrame f;
  f.frame_index = frame_index;
  for (std::size_t i = 0; i < s.model.size(); ++i) {
    if (!s.state.alive[i])
      continue;
    f.grain_rows.push_back(s.model.grain_row[i]);
    f.position.push_back(s.state.position[i]);
    f.orientation.push_back(s.state.orientation[i]);
    f.velocity.push_back(s.state.velocity[i]);
    f.angular_velocity.push_back(
        mul(rotation_matrix(s.state.orientation[i]), s.state.angular_velocity[i]));
  }
  for (std::size_t p = 0; p < s.pairs.size(); ++p) {
    const PairResult& r = s.pair_results[p];
    if (r.nodes == 0)
      continue;
    const Pair& pair = s.pairs[p];
    ContactRecord c;
    c.first = s.model.grain_row[pair.a];
    c.second = s.model.grain_row[pair.b];
    c.force = r.force_on_a;
    c.branch = s.state.position[pair.b] - s.state.position[pair.a];
    c.point = r.weight > 0 ? (1 / r.weight) * r.weighted_point : s.state.position[pair.a];
    f.contacts.push_back(c);
  }
  for (std::size_t p = 0; p < s.wall_pairs.size(); ++p) {
    const WallResult& r = s.wall_results[p];
    if (r.nodes == 0)
      continue;
    ContactRecord c;
    c.first = s.model.grain_row[s.wall_pairs[p].body];
    c.second = ContactRecord::wall_contact;
    c.force = r.force;
    c.point =
        r.weight > 0 ? (1 / r.weight) * r.weighted_point : s.state.position[s.wall_pairs[p].body];
    c.branch = c.point - s.state.position[s.wall_pairs[p].body];
    f.contacts.push_back(c);
  }
  for (const Bond& b : s.bonds) {
    BondRecord r;
    r.first = s.model.grain_row[b.a];
    r.second = s.model.grain_row[b.b];
    r.intact = b.intact;
    r.normal_force = b.normal_force * b.normal;
    r.shear_force = b.shear_force;
    r.moment = b.twist * b.normal + b.bending;
    f.bonds.push_back(r);
  }
  f.kinetic_energy = s.energies.kinetic();
  f.unbalanced_force_ratio = s.statistics.unbalanced_force_ratio;
  f.steps = s.state.step;
  f.time_step = s.model.time_step;
  return f;
}

}  // namespace burrow::dem
