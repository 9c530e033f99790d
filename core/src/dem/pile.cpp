#include "burrow/dem/pile.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

#include "burrow/dem/model.h"
#include "burrow/dem/shapes.h"
#include "burrow/dem/simulate_stage.h"
#include "burrow/dem/simulation.h"
#include "burrow/error.h"

namespace burrow::dem {

namespace {

// The paper's kinetic-energy criterion is 5 kg·voxel²/s² at its 70 µm scans.
constexpr double reference_voxel_m = 70e-6;

}  // namespace

void apply_free_grain_laws(DemModel& model, const Parameters& parameters, bool cohesion,
                           double grain_diameter) {
  const DemParameters& p = parameters.dem;
  // The same contact law as simulate: the pile and the silo check the engine that
  // re-runs the excavation, both-way node tests and the step bound included.
  model.contact = contact_law(p);
  model.global_damping = p.global_damping;
  model.gravity = {0, 0, -p.gravity};
  model.bonds = BondLaw{};
  if (cohesion) {
    const BondParameters& b = parameters.bonds;
    const double strength = capillary_bond_strength(b);
    model.bonds.enabled = true;
    model.bonds.area = b.area_mm2 * 1e-6;
    model.bonds.normal_strength = b.normal_strength_factor * strength;
    model.bonds.shear_strength = b.shear_to_normal_strength * model.bonds.normal_strength;
    model.bonds.normal_stiffness = b.stiffness_factor * strength / reference_voxel_m;
    model.bonds.shear_stiffness = b.shear_to_normal_stiffness * model.bonds.normal_stiffness;
    model.bonds.gap = b.gap_mm * 1e-3;
    model.bonds.creation_interval_steps = b.creation_interval_steps;
  }
  model.verlet_skin = std::max(0.1 * grain_diameter, 1.05 * model.bonds.gap);
  model.node_skin = node_skin_per_radius * 0.5 * grain_diameter;
  model.time_step =
      p.time_step > 0 ? p.time_step : p.time_step_factor * model.stability_time_step();
}

PileResult run_pile(const Parameters& parameters, const PileOptions& o, Progress progress) {
  if (o.grains < 20 || !(o.grain_diameter_mm > 0) || !(o.size_spread >= 0) ||
      !(o.size_spread < 0.5) || o.nodes < 20 || !(o.middle_to_long > 0) ||
      !(o.middle_to_long <= 1) || !(o.short_to_long > 0) ||
      !(o.short_to_long <= o.middle_to_long) || !(o.column_radius_diameters >= 1) ||
      o.max_steps < 1 || o.check_interval_steps < 1) {
    throw ParameterError(
        "pile: " + std::to_string(o.grains) + " grains of " + std::to_string(o.grain_diameter_mm) +
        " mm (spread " + std::to_string(o.size_spread) + "), " + std::to_string(o.nodes) +
        " nodes, axes 1:" + std::to_string(o.middle_to_long) + ":" +
        std::to_string(o.short_to_long) + ", column radius " +
        std::to_string(o.column_radius_diameters) +
        " d; expected ≥ 20 grains, a positive size, spread < 0.5, ≥ 20 nodes, 0 < c ≤ b ≤ 1 "
        "and a column of at least one diameter");
  }
  const auto started = std::chrono::steady_clock::now();
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> size(1.0, o.size_spread);
  std::uniform_real_distribution<double> unit(-1, 1);
  const double d = o.grain_diameter_mm * 1e-3;
  const double density = parameters.dem.density;

  progress.begin_step("shaping grains");
  auto shapes = std::make_shared<AvatarSet>();
  std::vector<double> equivalent_radius(o.grains);
  const double axis_scale = std::cbrt(o.middle_to_long * o.short_to_long);
  double longest_semi_axis = 0;
  for (std::size_t i = 0; i < o.grains; ++i) {
    const double r = 0.5 * d * std::clamp(size(rng), 0.6, 1.4);
    equivalent_radius[i] = r;
    const double a = r / axis_scale;
    longest_semi_axis = std::max(longest_semi_axis, a);
    append_ellipsoid(*shapes, {a, o.middle_to_long * a, o.short_to_long * a}, density, o.nodes, 8);
    progress.update(0.05 * double(i + 1) / double(o.grains));
  }
  DemModel model;
  model.shapes = shapes;
  for (std::size_t i = 0; i < o.grains; ++i) {
    model.add_body(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i));
  }
  // The column: a square lattice inside its radius, layer on layer (alternate layers
  // shifted), jittered so that the collapse is not a crystal's. Grains lie flat (short
  // axis vertical, random heading), which packs the column 1.4 times lower than random
  // orientations would and so shortens the fall.
  DemState state;
  state.resize(model.size());
  const double spacing = 2.04 * longest_semi_axis;
  const double layer_height = 2.1 * o.short_to_long * longest_semi_axis;
  const double column = o.container_radius_mm > 0 ? std::min(o.column_radius_diameters * d,
                                                             o.container_radius_mm * 1e-3 - 0.1 * d)
                                                  : o.column_radius_diameters * d;
  std::vector<Vec3> sites;
  for (int layer = 0; sites.size() < o.grains; ++layer) {
    const double z = 0.8 * d + layer * layer_height;
    const double shift = (layer % 2) * 0.5 * spacing;
    for (double x = -column; x <= column; x += spacing) {
      for (double y = -column; y <= column; y += spacing) {
        const double px = x + shift, py = y + shift;
        if (std::hypot(px, py) <= column - 0.5 * spacing && sites.size() < o.grains) {
          sites.push_back({px + 0.05 * d * unit(rng), py + 0.05 * d * unit(rng), z});
        }
      }
    }
    if (layer > 100000) {
      throw ParameterError("pile: the column of radius " +
                           std::to_string(o.column_radius_diameters) +
                           " diameters holds no grain; expected a wider column");
    }
  }
  for (std::size_t i = 0; i < o.grains; ++i) {
    state.position[i] = sites[i];
    const double heading = std::numbers::pi * unit(rng);
    state.orientation[i] = {std::cos(heading / 2), 0, 0, std::sin(heading / 2)};
  }
  const double column_top = sites.back()[2];

  const DemParameters& p = parameters.dem;
  apply_free_grain_laws(model, parameters, o.cohesion, d);
  model.walls = {plane_wall({0, 0, 0}, {0, 0, 1})};
  if (o.container_radius_mm > 0) {
    model.walls.push_back(frustum_side_wall({0, 0, 0}, o.container_radius_mm * 1e-3,
                                            o.container_radius_mm * 1e-3, 2 * column_top));
  }

  PileResult out;
  out.time_step = model.time_step;
  out.kinetic_energy_threshold =
      p.kinetic_energy_threshold_kg_vox2_per_s2 * reference_voxel_m * reference_voxel_m;
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  // The fall. Under the paper's damping (100/s) a grain falls at most at g/α = 0.1 m/s,
  // so a column 0.1 m tall would take a second of simulated time to come down; the fall
  // runs with `fall_damping` (30/s by default: 0.33 m/s, which the node springs stop
  // within a fraction of a radius) for 1.5 × the time a grain from the top needs, the
  // rest to rest with the paper's damping (the benchmark settles its packings the same
  // way). Faster falls (10/s) splash the grains into a flat heap.
  std::int64_t steps = 0;
  const bool poured = o.fall_damping > 0 && o.fall_damping < model.global_damping;
  if (poured) {
    DemModel falling = model;
    falling.global_damping = o.fall_damping;
    const double terminal = std::abs(model.gravity[2]) / o.fall_damping;
    const auto fall_steps = std::min<std::int64_t>(
        o.max_steps,
        static_cast<std::int64_t>(1.5 * (column_top / terminal + 0.02) / model.time_step));
    Simulation fall(falling, state);
    progress.begin_step("pouring the grains");
    while (steps < fall_steps) {
      progress.check_cancelled();
      const std::int64_t n = std::min(o.check_interval_steps, fall_steps - steps);
      arena.execute([&] { fall.step(n); });
      steps += n;
      progress.update(0.05 + 0.45 * double(steps) / double(fall_steps));
    }
    state = fall.state();
    state.step = 0;
  }
  Simulation sim(model, state);
  progress.begin_step("coming to rest");
  while (steps < o.max_steps) {
    progress.check_cancelled();
    const std::int64_t n = std::min(o.check_interval_steps, o.max_steps - steps);
    arena.execute([&] { sim.step(n); });
    steps += n;
    const double ke = sim.energies().kinetic();
    const double ratio = sim.statistics().unbalanced_force_ratio;
    // Not before the grains have had time to fall: at rest in the column's first steps
    // the energy is below any threshold.
    const bool fallen = steps * model.time_step > 0.05 || poured;
    if (fallen && ke < out.kinetic_energy_threshold && ratio < p.unbalanced_force_tolerance) {
      out.converged = true;
      break;
    }
    std::array<char, 96> detail{};
    std::snprintf(detail.data(), detail.size(), "step %lld, KE %.3g J, unbalanced %.3g",
                  static_cast<long long>(steps), ke, ratio);
    progress.update(0.5 + 0.45 * double(steps) / double(o.max_steps), detail.data());
  }
  out.steps = steps;
  out.kinetic_energy = sim.energies().kinetic();
  out.unbalanced_force_ratio = sim.statistics().unbalanced_force_ratio;

  // The pile as a project: grains at rest, their avatars there, the frame with contacts.
  progress.begin_step("measuring the pile");
  SimulationFrame frame = sim.frame(0);
  Project& project = out.project;
  project.name = "pile";
  project.parameters = parameters;
  AvatarSet placed = *shapes;
  GrainTable& g = project.grains;
  g.resize(o.grains);
  for (std::size_t i = 0; i < o.grains; ++i) {
    g.id[i] = static_cast<std::uint32_t>(i + 1);
    placed.grain_id[i] = g.id[i];
    placed.center_of_mass[i] = sim.state().position[i];
    placed.orientation[i] = sim.state().orientation[i];
    g.volume[i] = shapes->mass[i] / density;
    g.centroid[i] = sim.state().position[i];
    g.orientation[i] = sim.state().orientation[i];
    g.principal_inertia[i] = shapes->principal_inertia[i];
    g.equivalent_radius[i] = equivalent_radius[i];
    g.radius[i] = shapes->bounding_radius[i];
  }
  project.avatars = std::move(placed);
  project.simulation_frames.push_back(std::move(frame));
  project.set_provenance(make_provenance("repose", parameters, {"stage:repose"}));
  out.measurement = analysis::measure_angle_of_repose(g.centroid);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  progress.update(1.0);
  return out;
}

}  // namespace burrow::dem
