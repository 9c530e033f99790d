#include "burrow/dem/benchmark.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "burrow/dem/shapes.h"
#include "burrow/dem/simulation.h"
#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
#include "burrow/params/parameters.h"
#include "burrow/synth/sphere_packing.h"
#include "engine.h"

namespace burrow::dem {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void write_packing(const std::filesystem::path& path, const DemModel& model, const DemState& state,
                   const std::vector<Vec3>& class_axes, double density, std::size_t nodes) {
  std::string text = "# burrow bench dem packing (SI units)\n";
  char line[512];
  const auto constant = [&](const char* key, double value) {
    std::snprintf(line, sizeof line, "# %s = %.17g\n", key, value);
    text += line;
  };
  constant("time_step", model.time_step);
  constant("normal_stiffness", model.contact.normal_stiffness);
  constant("shear_stiffness", model.contact.shear_stiffness);
  constant("friction", model.contact.friction);
  constant("restitution", model.contact.restitution);
  constant("density", density);
  constant("global_damping", model.global_damping);
  constant("gravity", model.gravity[2]);
  constant("cells_per_radius", 10);
  constant("nodes", static_cast<double>(nodes));
  constant("floor_z", 0);
  text += "grain,a,b,c,x,y,z,qw,qx,qy,qz\n";
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (!state.alive[i])
      continue;
    const Vec3& a = class_axes[model.shape[i]];
    const Vec3& x = state.position[i];
    const Quat& q = state.orientation[i];
    std::snprintf(line, sizeof line,
                  "%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", i, a[0],
                  a[1], a[2], x[0], x[1], x[2], q[0], q[1], q[2], q[3]);
    text += line;
  }
  io::write_file_atomically(path, text);
}

DemBenchmarkResult run(const DemBenchmarkOptions& options, Progress progress) {
  if (options.grains < 2 || options.nodes < 1 || options.timed_steps < 1)
    throw ParameterError("bench dem: --grains " + std::to_string(options.grains) + ", --nodes " +
                         std::to_string(options.nodes) +
                         "; expected at least 2 grains, 1 node and 1 timed step");
  DemBenchmarkResult out;
  out.grains = options.grains;
  out.nodes = options.nodes;
  out.threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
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
  model.time_step = p.dem.time_step_factor * model.stability_time_step();
  out.time_step = model.time_step;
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
      progress.update(0.3 + 0.5 * k / std::max(1, options.settle_steps));
    }
    state = pre.state();
  }
  Simulation sim(model, state);
  for (int k = falling_steps; k < options.settle_steps; k += 50) {
    progress.check_cancelled();
    sim.step(std::min(50, options.settle_steps - k));
    progress.update(0.3 + 0.5 * k / std::max(1, options.settle_steps));
  }
  out.seconds_settling = since(t1);

  progress.begin_step("timing");
  std::uint64_t tests = 0;
  double contacts = 0;
  const auto t2 = Clock::now();
  for (int k = 0; k < options.timed_steps; ++k) {
    sim.step();
    tests += sim.statistics().node_tests;
    contacts += static_cast<double>(sim.statistics().contacts);
  }
  out.seconds_timed = since(t2);
  progress.update(1);
  const double grain_steps = static_cast<double>(options.grains) * options.timed_steps;
  out.grain_steps_per_s = grain_steps / out.seconds_timed;
  out.ns_per_node_test = tests > 0 ? out.seconds_timed * 1e9 / static_cast<double>(tests) : 0;
  out.node_tests_per_grain_step = static_cast<double>(tests) / grain_steps;
  out.contacts_per_grain = contacts / grain_steps;
  // The same window again from here on other thread counts (the settling is the costly part).
  for (int t : options.also_threads) {
    tbb::task_arena other(t);
    const double seconds = other.execute([&] {
      const auto start = Clock::now();
      sim.step(options.timed_steps);
      return since(start);
    });
    out.also_threads.push_back({t, grain_steps / seconds});
  }

  if (!options.export_packing.empty()) {
    progress.begin_step("exporting the packing");
    write_packing(options.export_packing, model, sim.state(), class_axes, density, options.nodes);
    DemModel plain = model;
    plain.bonds.enabled = false;
    plain.walls.resize(1);  // the floor
    Simulation other(plain, sim.state());
    std::uint64_t plain_tests = 0;
    double plain_contacts = 0;
    const auto start = Clock::now();
    for (int k = 0; k < options.timed_steps; ++k) {
      other.step();
      plain_tests += other.statistics().node_tests;
      plain_contacts += static_cast<double>(other.statistics().contacts);
    }
    out.plain_grain_steps_per_s = grain_steps / since(start);
    out.plain_node_tests_per_grain_step = static_cast<double>(plain_tests) / grain_steps;
    out.plain_contacts_per_grain = plain_contacts / grain_steps;
  }

  double avatar_bytes = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const AvatarView v = shapes->view(model.shape[i]);
    avatar_bytes += static_cast<double>(v.phi.size() * sizeof(float) +
                                        v.nodes.size() * sizeof(std::array<float, 3>)) +
                    200;  // per-avatar header arrays
  }
  // Per body: state, forces, rotation cache and energies. Per candidate pair: its record
  // and result, and two spring buffers (current and scratch) for its touching nodes.
  const StepStatistics& stats = sim.statistics();
  const double state_bytes = sizeof(Vec3) * 6 + sizeof(Quat) + sizeof(detail::Mat3) + 8 * 8;
  const double pair_bytes =
      static_cast<double>(stats.candidate_pairs) *
          (sizeof(detail::Pair) + sizeof(detail::PairResult)) +
      2.0 * static_cast<double>(stats.node_contacts) * sizeof(detail::NodeSpring);
  const double bond_bytes = static_cast<double>(stats.intact_bonds + stats.broken_bonds) *
                            (sizeof(detail::Bond) + sizeof(detail::BondResult));
  out.bytes_per_grain =
      (avatar_bytes + pair_bytes + bond_bytes) / static_cast<double>(model.size()) + state_bytes;
  return out;
}

}  // namespace

DemBenchmarkResult run_dem_benchmark(const DemBenchmarkOptions& options, Progress progress) {
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  return arena.execute([&] { return run(options, progress); });
}

}  // namespace burrow::dem
