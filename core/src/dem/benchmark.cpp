#include "burrow/dem/benchmark.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "burrow/dem/settled_packing.h"
#include "burrow/dem/simulation.h"
#include "burrow/error.h"
#include "burrow/io/atomic_file.h"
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
  SettledPacking packing =
      settle_frustum_packing({options.grains, options.nodes, options.settle_steps, options.seed},
                             progress.sub_range(0, 0.8));
  const DemModel& model = packing.model;
  const std::shared_ptr<const AvatarSet>& shapes = model.shapes;
  const std::vector<Vec3>& class_axes = packing.class_axes;
  const double density = packing.density;
  out.time_step = model.time_step;
  out.seconds_building = packing.seconds_building;
  out.seconds_settling = packing.seconds_settling;
  Simulation& sim = *packing.simulation;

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
  if (options.both_ways) {
    progress.begin_step("timing both-way node tests");
    DemModel both = model;
    both.contact.both_ways = true;
    DemState state = sim.state();
    Simulation both_sim(both, state);
    both_sim.step(options.timed_steps);  // the first steps make the reverse node lists
    std::uint64_t both_tests = 0;
    const auto start = Clock::now();
    for (int k = 0; k < options.timed_steps; ++k) {
      both_sim.step();
      both_tests += both_sim.statistics().node_tests;
    }
    out.both_ways_grain_steps_per_s = grain_steps / since(start);
    out.both_ways_node_tests_per_grain_step = static_cast<double>(both_tests) / grain_steps;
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
    // The nodes twice: as the avatar holds them, and the engine's coordinate lanes.
    avatar_bytes += static_cast<double>(v.phi.size() * sizeof(float) +
                                        v.nodes.size() * sizeof(std::array<float, 3>) +
                                        (v.nodes.size() + 3) / 4 * 4 * 3 * sizeof(float)) +
                    200;  // per-avatar header arrays
  }
  // Per body: state, forces, rotation cache and energies. Per candidate pair: its record
  // and result, its node list, and two spring buffers (current and scratch) for its
  // touching nodes.
  const StepStatistics& stats = sim.statistics();
  const double state_bytes = sizeof(Vec3) * 6 + sizeof(Quat) + sizeof(detail::Mat3) + 8 * 8;
  const double pair_bytes =
      static_cast<double>(stats.candidate_pairs) *
          (sizeof(detail::Pair) + sizeof(detail::PairResult)) +
      static_cast<double>(stats.listed_nodes) * sizeof(detail::ListedNode) +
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
