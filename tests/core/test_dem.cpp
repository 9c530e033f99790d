// LS-DEM engine: the verification cases with analytic answers, determinism across thread
// counts, exact resumption from checkpoints, and refusal of unphysical input.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "burrow/analysis/tunnel_forces.h"
#include "burrow/dem/arching.h"
#include "burrow/dem/shapes.h"
#include "burrow/dem/silo.h"
#include "burrow/dem/simulate_stage.h"
#include "burrow/dem/simulation.h"
#include "burrow/dem/verification.h"
#include "burrow/error.h"
#include "burrow/progress.h"
#include "dem_drop.h"

namespace burrow::dem {
namespace {

class Verification : public ::testing::TestWithParam<std::string> {};

TEST_P(Verification, MatchesItsAnalyticAnswer) {
  const VerificationCase c = run_verification_case(GetParam());
  EXPECT_TRUE(c.passed) << c.name << ": measured " << c.measured << ", expected " << c.expected
                        << ", relative error " << c.relative_error << " > " << c.tolerance;
}

INSTANTIATE_TEST_SUITE_P(Lsdem, Verification, ::testing::ValuesIn(verification_case_names()),
                         [](const auto& param_info) { return param_info.param; });

TEST(DemVerification, SphereOnPlaneConvergesWithNodeCount) {
  double previous = 1;
  for (const char* name :
       {"sphere_on_plane_nodes_250", "sphere_on_plane_nodes_1000", "sphere_on_plane_nodes_4000"}) {
    const VerificationCase c = run_verification_case(name);
    EXPECT_LT(c.relative_error, previous) << name;
    previous = c.relative_error;
  }
}

TEST(DemVerification, UnknownCaseIsRefused) {
  EXPECT_THROW((void)run_verification_case("no_such_case"), ParameterError);
}

using test_scenes::Drop;

DemState run_drop(int threads, int steps) {
  Drop d;
  tbb::task_arena arena(threads);
  return arena.execute([&] {
    Simulation sim(d.model, d.state);
    sim.step(steps);
    EXPECT_GT(sim.statistics().contacts, 10u);  // it did touch: the test means something
    return sim.state();
  });
}

TEST(DemEngine, TrajectoriesAreBitIdenticalForAnyThreadCount) {
  const DemState one = run_drop(1, 12000);
  const DemState two = run_drop(2, 12000);
  EXPECT_TRUE(one == two);
  EXPECT_TRUE(run_drop(2, 12000) == two);
}

TEST(DemEngine, NodeListsGiveExactlyTheForcesOfTestingEveryNode) {
  // Forty grains fall, collide, roll and settle: their pairs' node lists are made again
  // and again, and one node left out that could touch would change the trajectory.
  struct Run {
    DemState state;
    std::size_t rebuilds = 0;
    std::uint64_t tests = 0, listed = 0;
  };
  const auto run = [](double skin) {
    Drop d;
    d.model.node_skin = skin;
    Simulation sim(d.model, d.state);
    Run r;
    for (int k = 0; k < 12000; ++k) {
      sim.step();
      r.rebuilds += sim.statistics().node_list_rebuilds;
      r.tests += sim.statistics().node_tests;
      r.listed += sim.statistics().listed_nodes;
    }
    EXPECT_GT(sim.statistics().contacts, 10u);
    r.state = sim.state();
    return r;
  };
  const Run every = run(0);
  EXPECT_EQ(every.rebuilds, 0u);
  EXPECT_EQ(every.listed, 0u);
  for (double skin : {2e-6, 20e-6, 0.3e-3}) {  // from 0.25 % to 38 % of the smallest semi-axis
    const Run listed = run(skin);
    EXPECT_TRUE(listed.state == every.state) << "skin " << skin;
    EXPECT_GT(listed.rebuilds, 50u) << "skin " << skin;  // the lists were made again
    EXPECT_LT(listed.tests, every.tests) << "skin " << skin;
  }
}

TEST(DemEngine, GrainsSettleOnTheFloorInsideTheFrustum) {
  Drop d;
  Simulation sim(d.model, d.state);
  sim.step(12000);
  EXPECT_GT(sim.statistics().contacts, 10u);
  for (const Vec3& x : sim.state().position) {
    EXPECT_GT(x[2], 0.5e-3);  // above the floor by more than the smallest semi-axis' half
    EXPECT_LT(std::hypot(x[0], x[1]), 7.5e-3);
  }
  EXPECT_GT(sim.statistics().intact_bonds, 0u);
}

// The engine names the first body whose state stops being finite (a gravity of 10³⁰⁰ m/s²,
// which params --check refuses, let in by hand).
TEST(DemEngine, TheFirstNonFiniteBodyIsNamed) {
  Drop d;
  Simulation healthy(d.model, d.state);
  healthy.step(10);
  EXPECT_EQ(healthy.statistics().non_finite_body, StepStatistics::no_body);
  d.model.gravity = {0, 0, -1e300};
  Simulation sim(d.model, d.state);
  std::int64_t steps = 0;
  while (sim.statistics().non_finite_body == StepStatistics::no_body && steps < 100) {
    sim.step();
    ++steps;
  }
  EXPECT_LT(steps, 100);
  EXPECT_EQ(sim.statistics().non_finite_body, 0u);  // every body falls alike; the first named
}

TEST(DemEngine, ResumingACheckpointContinuesExactly) {
  Drop d;
  Simulation straight(d.model, d.state);
  straight.step(12000);
  Simulation first(d.model, d.state);
  first.step(8000);
  std::stringstream saved;
  first.save(saved);
  Simulation resumed = Simulation::load(d.model, saved);
  resumed.step(4000);
  EXPECT_TRUE(resumed.state() == straight.state());
  EXPECT_TRUE(resumed.frame(1) == straight.frame(1));
}

TEST(DemEngine, CaltechNodeCapScalesAPairsForceAndIsOffByDefault) {
  // A sphere pressed into the floor: about 60 of its 1,000 nodes are inside.
  const auto press = [](std::int64_t cap, std::size_t& nodes) {
    auto shapes = std::make_shared<AvatarSet>();
    append_sphere(*shapes, 1e-3, 2650, fibonacci_directions(1000));
    DemModel model;
    model.shapes = shapes;
    model.add_body(0, 0);
    model.walls = {plane_wall({0, 0, 0}, {0, 0, 1})};
    model.contact.max_contact_nodes = cap;
    model.gravity = {0, 0, 0};
    model.verlet_skin = 0.2e-3;
    model.time_step = 1e-7;
    DemState state;
    state.resize(1);
    state.position[0] = {0, 0, 0.94e-3};
    Simulation sim(model, state);
    sim.step();
    nodes = sim.statistics().node_contacts;
    return sim.contact_forces()[0][2];
  };
  EXPECT_EQ(DemModel{}.contact.max_contact_nodes, 0);
  std::size_t nodes = 0, capped_nodes = 0;
  const double free = press(0, nodes);
  const double capped = press(16, capped_nodes);
  ASSERT_GT(nodes, 16u);
  EXPECT_EQ(capped_nodes, nodes);
  EXPECT_GT(free, 0);
  EXPECT_NEAR(capped, free * 16.0 / static_cast<double>(nodes), 1e-12 * free);
}

TEST(DemEngine, TruncatedCheckpointIsRefused) {
  Drop d;
  Simulation sim(d.model, d.state);
  sim.step(50);
  std::stringstream saved;
  sim.save(saved);
  const std::string whole = saved.str();
  std::stringstream truncated(whole.substr(0, whole.size() / 2));
  EXPECT_THROW((void)Simulation::load(d.model, truncated), FileError);
  std::stringstream garbage("not a checkpoint at all");
  EXPECT_THROW((void)Simulation::load(d.model, garbage), FileError);
}

TEST(DemEngine, UnphysicalModelsAreRefused) {
  Drop d;
  DemModel negative = d.model;
  negative.contact.normal_stiffness = -1;
  EXPECT_THROW(Simulation(negative, d.state), ParameterError);
  DemModel too_long = d.model;
  too_long.time_step = 2 * d.model.stability_time_step();
  EXPECT_THROW(Simulation(too_long, d.state), ParameterError);
  DemModel not_a_number = d.model;
  not_a_number.contact.friction = std::nan("");
  EXPECT_THROW(Simulation(not_a_number, d.state), ParameterError);
}

/// A project made by hand: 40 ellipsoid grains in a frustum, two frames removing three.
Project small_project() {
  Drop d;
  Project p;
  p.name = "drop";
  p.container = {{0, 0, 0}, 6.5e-3, 7.5e-3, 20e-3};
  Scan reference;
  reference.role = ScanRole::reference;
  reference.volume.spacing = {70e-6, 70e-6, 70e-6};
  p.scans.push_back(reference);
  p.grains.resize(40);
  for (std::size_t i = 0; i < 40; ++i) {
    const AvatarView v = d.model.shapes->view(i % 2);
    p.grains.id[i] = static_cast<std::uint32_t>(i + 1);
    p.grains.centroid[i] = d.state.position[i];
    p.avatars.append(static_cast<std::uint32_t>(i + 1), v.grid_dims, v.grid_spacing, v.grid_origin,
                     v.phi, v.nodes, v.mass, d.state.position[i], v.principal_inertia,
                     d.state.orientation[i]);
  }
  p.excavation.frame_indices = {1, 2};
  p.excavation.frame_times_minutes = {10, 20};
  p.excavation.removal_frame.assign(40, Excavation::never_removed);
  p.excavation.moved.assign(40, 0);
  p.excavation.removal_frame[39] = 1;
  p.excavation.removal_frame[38] = 2;
  p.excavation.removal_frame[37] = 2;
  p.parameters.dem.max_steps_per_frame = 600;
  p.parameters.dem.unbalanced_force_tolerance = 1e-9;  // run every frame to the step cap
  p.parameters.dem.force_balance_criterion = true;
  return p;
}

TEST(DemSimulateStage, RemovesGrainsFrameByFrame) {
  const Project p = small_project();
  const SimulateResult r = run_simulate_stage(p, p.parameters, {});
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(r.frames[0].grain_rows.size(), 40u);
  EXPECT_EQ(r.frames[1].grain_rows.size(), 39u);
  EXPECT_EQ(r.frames[2].grain_rows.size(), 37u);
  EXPECT_EQ(r.report[2].removed, 2u);
  for (const SimulationFrame& f : r.frames)
    EXPECT_EQ(f.steps, 600);
  Project applied = p;
  apply_simulate_result(applied, r, p.parameters);
  EXPECT_EQ(applied.simulation_frames.size(), 3u);
  EXPECT_NE(applied.provenance_of("simulate"), nullptr);
}

TEST(DemSimulateStage, LiveSnapshotsShowTheRunningStateAndChangeNothing) {
  const Project p = small_project();
  const SimulateResult quiet = run_simulate_stage(p, p.parameters, {});
  SimulateOptions options;
  std::vector<SimulationFrame> snapshots;
  options.on_snapshot = [&snapshots](SimulationFrame&& f) { snapshots.push_back(std::move(f)); };
  options.snapshot_interval_s = 0;  // at every equilibrium check
  const SimulateResult watched = run_simulate_stage(p, p.parameters, options);
  ASSERT_EQ(watched.frames.size(), quiet.frames.size());
  for (std::size_t k = 0; k < quiet.frames.size(); ++k)
    EXPECT_TRUE(watched.frames[k] == quiet.frames[k]) << "frame " << k;
  // 600 steps of the relaxed start, then 600 steps a frame, checked every 100: six
  // snapshots each, steps counting up.
  ASSERT_EQ(snapshots.size(), 24u);
  EXPECT_EQ(snapshots[0].frame_index, 0);
  EXPECT_EQ(snapshots[0].steps, 100);
  EXPECT_EQ(snapshots[5].steps, 600);
  EXPECT_EQ(snapshots[6].frame_index, 0);
  EXPECT_EQ(snapshots[6].steps, 100);
  EXPECT_EQ(snapshots[12].frame_index, quiet.frames[1].frame_index);
  EXPECT_EQ(snapshots[12].grain_rows.size(), 39u);
  EXPECT_EQ(snapshots[12].steps, 100);
  // The last snapshot of a frame is that frame's recorded state.
  EXPECT_EQ(snapshots[23].position, quiet.frames[2].position);
}

TEST(DemSimulateStage, AnInterruptedRunResumesToTheSameFrames) {
  const Project p = small_project();
  const SimulateResult straight = run_simulate_stage(p, p.parameters, {});
  const auto checkpoint = std::filesystem::temp_directory_path() /
                          ("burrow-test-" + std::to_string(::getpid()) + ".ckpt");
  std::filesystem::remove(checkpoint);
  SimulateOptions options;
  options.checkpoint = checkpoint;
  options.stop_after_steps = 900;  // in the middle of frame 1
  EXPECT_THROW((void)run_simulate_stage(p, p.parameters, options), Cancelled);
  ASSERT_TRUE(std::filesystem::exists(checkpoint));
  // Frame 0 is finished and in its own file; frame 1 is not.
  EXPECT_TRUE(std::filesystem::exists(checkpoint_frame_path(checkpoint, 0)));
  EXPECT_FALSE(std::filesystem::exists(checkpoint_frame_path(checkpoint, 1)));
  // A lost frame file is named, not silently re-run or skipped.
  const auto frame0 = checkpoint_frame_path(checkpoint, 0);
  const auto kept = std::filesystem::path(frame0.string() + ".kept");
  std::filesystem::rename(frame0, kept);
  try {
    (void)run_simulate_stage(p, p.parameters, options);
    ADD_FAILURE() << "a checkpoint without its frame file was resumed";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(frame0.string()), std::string::npos) << e.what();
  }
  std::filesystem::rename(kept, frame0);
  options.stop_after_steps = 0;
  const SimulateResult resumed = run_simulate_stage(p, p.parameters, options);
  EXPECT_TRUE(resumed.resumed);
  ASSERT_EQ(resumed.frames.size(), straight.frames.size());
  for (std::size_t k = 0; k < straight.frames.size(); ++k) {
    EXPECT_TRUE(resumed.frames[k] == straight.frames[k]) << "frame " << k;
    EXPECT_EQ(resumed.report[k].steps, straight.report[k].steps) << "frame " << k;
    EXPECT_EQ(resumed.report[k].removed, straight.report[k].removed) << "frame " << k;
  }
  Project other = p;
  other.parameters.dem.friction = 0.3;
  EXPECT_THROW((void)run_simulate_stage(other, other.parameters, options), FileError);
  remove_checkpoint(checkpoint);
  EXPECT_FALSE(std::filesystem::exists(checkpoint));
  for (std::size_t k = 0; k < straight.frames.size(); ++k)
    EXPECT_FALSE(std::filesystem::exists(checkpoint_frame_path(checkpoint, k))) << k;
}

TEST(DemArching, DigsTheTunnelFrameByFrameAndMeasuresEveryFrame) {
  ArchingOptions o;
  o.grains = 160;
  o.nodes = 60;
  o.settle_steps = 2000;
  o.frames = 2;
  o.tunnel_radius = 2.5e-3;
  Parameters p;
  p.dem.max_steps_per_frame = 600;  // the protocol, not equilibrium, is under test here
  const ArchingResult r = run_arching_check(o, p);
  const Project& project = r.project;
  ASSERT_EQ(project.grains.size(), 160u);
  ASSERT_EQ(project.avatars.size(), 160u);
  ASSERT_EQ(project.simulation_frames.size(), 3u);
  ASSERT_EQ(r.forces.size(), 3u);
  // Every dug grain lies within the radius of the tunnel's axis, and grains dug in frame 1
  // are nearer the mouth (higher) on average than those dug in frame 2.
  std::size_t dug[3] = {0, 0, 0};
  double height[3] = {0, 0, 0};
  for (std::size_t row = 0; row < project.grains.size(); ++row) {
    const std::int32_t f = project.excavation.removal_frame[row];
    if (f == Excavation::never_removed)
      continue;
    ASSERT_TRUE(f == 1 || f == 2) << f;
    ++dug[f];
    height[f] += project.grains.centroid[row][2];
  }
  ASSERT_GT(dug[1], 0u);
  ASSERT_GT(dug[2], 0u);
  EXPECT_GT(height[1] / double(dug[1]), height[2] / double(dug[2]));
  // The tunnel's segment, as the check lays it: from the surface (mean height of the top
  // tenth of the grains), half its horizontal run before the axis, down at the angle.
  std::vector<double> z;
  for (std::size_t row = 0; row < project.grains.size(); ++row)
    z.push_back(project.grains.centroid[row][2]);
  std::sort(z.begin(), z.end(), std::greater<>());
  double surface = 0;
  for (std::size_t i = 0; i < 16; ++i)
    surface += z[i] / 16;
  const double angle = o.digging_angle_deg * std::numbers::pi / 180;
  const double length = o.depth_fraction * r.sand_height / std::sin(angle);
  const Vec3 mouth{project.container.axis_center[0] - 0.5 * length * std::cos(angle),
                   project.container.axis_center[1], surface};
  const Vec3 along{std::cos(angle), 0, -std::sin(angle)};
  for (std::size_t row = 0; row < project.grains.size(); ++row) {
    const Vec3& x = project.grains.centroid[row];
    const Vec3 d{x[0] - mouth[0], x[1] - mouth[1], x[2] - mouth[2]};
    const double t = std::clamp(d[0] * along[0] + d[1] * along[1] + d[2] * along[2], 0.0, length);
    const double gap = std::hypot(d[0] - t * along[0], d[1] - t * along[1], d[2] - t * along[2]);
    if (project.excavation.removal_frame[row] != Excavation::never_removed)
      EXPECT_LE(gap, o.tunnel_radius * (1 + 1e-12)) << "row " << row;  // nothing behind the mouth
    else
      EXPECT_GT(gap, o.tunnel_radius * (1 - 1e-12)) << "row " << row;  // nothing left inside
  }
  // Each frame simulates the grains still there, and the force analysis counts the dug.
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t gone = k == 0 ? 0 : (k == 1 ? dug[1] : dug[1] + dug[2]);
    EXPECT_EQ(project.simulation_frames[k].grain_rows.size(), 160u - gone) << k;
    EXPECT_EQ(r.forces[k].removed_so_far, gone) << k;
  }
  EXPECT_GT(r.forces[2].surface_grains, 0u);
  EXPECT_GT(r.forces[2].surface_mean_force, 0.0);
  EXPECT_GT(r.sand_height, 0.0);
  // The avatars sit where the settled packing left them: frame 0 starts there.
  for (std::size_t a = 0; a < project.avatars.size(); ++a)
    EXPECT_EQ(project.avatars.center_of_mass[a], project.grains.centroid[a]);
  ArchingOptions bad = o;
  bad.frames = 0;
  EXPECT_THROW((void)run_arching_check(bad, p), ParameterError);
  bad = o;
  bad.depth_fraction = 1;
  EXPECT_THROW((void)run_arching_check(bad, p), ParameterError);
  bad = o;
  bad.far_distance = 0;
  EXPECT_THROW((void)run_arching_check(bad, p), ParameterError);
  Parameters negative = p;
  negative.dem.normal_stiffness = -1;
  EXPECT_THROW((void)run_arching_check(o, negative), ParameterError);
}

// The paper's damped dynamics are the default; FIRE (dem.fire_relaxation) stays a choice,
// and each resumes just as exactly.
TEST(DemSimulateStage, ThePapersDampedDynamicsAreTheDefaultFireAChoiceBothResumeTheSame) {
  Project p = small_project();
  ASSERT_FALSE(p.parameters.dem.fire_relaxation);
  ASSERT_EQ(p.parameters.dem.sleep_velocity, 0);
  const SimulateResult damped = run_simulate_stage(p, p.parameters, {});
  Parameters fire = p.parameters;
  fire.dem.fire_relaxation = true;
  const SimulateResult relaxed = run_simulate_stage(p, fire, {});
  ASSERT_EQ(damped.frames.size(), relaxed.frames.size());
  EXPECT_FALSE(damped.frames[0] == relaxed.frames[0]);
  for (const Parameters& chosen : {p.parameters, fire}) {
    const SimulateResult& uninterrupted = chosen.dem.fire_relaxation ? relaxed : damped;
    const auto checkpoint = std::filesystem::temp_directory_path() /
                            ("burrow-test-damped-" + std::to_string(::getpid()) + ".ckpt");
    std::filesystem::remove(checkpoint);
    SimulateOptions options;
    options.checkpoint = checkpoint;
    options.stop_after_steps = 900;
    EXPECT_THROW((void)run_simulate_stage(p, chosen, options), Cancelled);
    options.stop_after_steps = 0;
    const SimulateResult resumed = run_simulate_stage(p, chosen, options);
    EXPECT_TRUE(resumed.resumed);
    ASSERT_EQ(resumed.frames.size(), uninterrupted.frames.size());
    for (std::size_t k = 0; k < uninterrupted.frames.size(); ++k)
      EXPECT_TRUE(resumed.frames[k] == uninterrupted.frames[k]) << "frame " << k;
    remove_checkpoint(checkpoint);
  }
}

// Two grains nearly at one place (a duplicated grain): the run stops at the first check
// with a NumericalError naming the frame, the step and both grains, and the checkpoint it
// leaves is the last good state, not the bad one.
TEST(DemSimulateStage, ARunThatGoesBadStopsNamingFrameStepAndGrains) {
  Project p = small_project();
  AvatarSet avatars;
  for (std::size_t a = 0; a < p.avatars.size(); ++a) {
    const AvatarView v = p.avatars.view(a);
    Vec3 x = p.avatars.center_of_mass[a == 39 ? 38 : a];
    if (a == 39)
      x[0] += 0.4e-3;
    avatars.append(p.avatars.grain_id[a], v.grid_dims, v.grid_spacing, v.grid_origin, v.phi,
                   v.nodes, p.avatars.mass[a], x, p.avatars.principal_inertia[a],
                   p.avatars.orientation[a]);
  }
  p.avatars = std::move(avatars);
  const auto checkpoint = std::filesystem::temp_directory_path() /
                          ("burrow-test-bad-" + std::to_string(::getpid()) + ".ckpt");
  std::filesystem::remove(checkpoint);
  SimulateOptions options;
  options.checkpoint = checkpoint;
  try {
    (void)run_simulate_stage(p, p.parameters, options);
    ADD_FAILURE() << "the run went on";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("frame 0, step 100"), std::string::npos) << what;
    EXPECT_NE(what.find("grain 39 and grain 40"), std::string::npos) << what;
    EXPECT_NE(what.find("duplicated grain"), std::string::npos) << what;
  }
  EXPECT_FALSE(std::filesystem::exists(checkpoint));  // nothing good to keep yet
  // The same project without the duplicate runs.
  EXPECT_NO_THROW((void)run_simulate_stage(small_project(), small_project().parameters, {}));
}

/// Keeps every message a stage sends.
struct MessageLog : ProgressSink {
  std::vector<std::string> lines;
  void on_progress(const ProgressEvent&) override {}
  void on_message(std::string_view m) override { lines.emplace_back(m); }
  [[nodiscard]] std::size_t count(std::string_view what) const {
    return static_cast<std::size_t>(std::count_if(lines.begin(), lines.end(), [&](const auto& l) {
      return l.find(what) != std::string::npos;
    }));
  }
};

/// Four 2 mm cubes resting face-down on the floor of a frustum, 16 nodes a face, without
/// bonds: each rests on a face contact of 16 nodes.
Project cubes_on_the_floor() {
  Project p;
  p.name = "cubes";
  p.container = {{0, 0, 0}, 6.5e-3, 7.5e-3, 20e-3};
  Scan reference;
  reference.role = ScanRole::reference;
  reference.volume.spacing = {70e-6, 70e-6, 70e-6};
  p.scans.push_back(reference);
  AvatarSet shapes;
  append_box(shapes, {1e-3, 1e-3, 1e-3}, 2650, 4);
  const AvatarView v = shapes.view(0);
  p.grains.resize(4);
  for (std::uint32_t i = 0; i < 4; ++i) {
    const Vec3 x{(i % 2 ? 1.6e-3 : -1.6e-3), (i / 2 ? 1.6e-3 : -1.6e-3), 1e-3};
    p.grains.id[i] = i + 1;
    p.grains.centroid[i] = x;
    p.avatars.append(i + 1, v.grid_dims, v.grid_spacing, v.grid_origin, v.phi, v.nodes, v.mass, x,
                     v.principal_inertia, {1, 0, 0, 0});
  }
  p.excavation.frame_indices = {1};
  p.excavation.frame_times_minutes = {10};
  p.excavation.removal_frame.assign(4, Excavation::never_removed);
  p.excavation.moved.assign(4, 0);
  p.parameters.bonds.enabled = false;
  p.parameters.dem.max_steps_per_frame = 4000;
  return p;
}

// The cubes at the default step (stable to 24 nodes a contact) come to rest and warn of
// nothing. With dem.stable_contact_nodes = 1 a step of 0.95 is allowed, at which their
// 16-node face contacts are unstable: energy grows in the contacts, and the run says so
// once a frame, naming the frame, the step and the grain.
TEST(DemSimulateStage, AnEnergyJumpIsWarnedNamingFrameStepAndGrain) {
  const Project calm = cubes_on_the_floor();
  MessageLog quiet;
  const SimulateResult rest = run_simulate_stage(calm, calm.parameters, {}, Progress(&quiet, {}));
  EXPECT_EQ(quiet.count("energy jump"), 0u);
  EXPECT_EQ(quiet.count("deep overlap"), 0u);
  EXPECT_TRUE(rest.report.front().converged);

  Project unstable = cubes_on_the_floor();
  unstable.parameters.dem.stable_contact_nodes = 1;
  unstable.parameters.dem.time_step_factor = 0.95;
  MessageLog log;
  try {
    (void)run_simulate_stage(unstable, unstable.parameters, {}, Progress(&log, {}));
  } catch (const NumericalError&) {
    // It may also go far enough to stop; the warning came first.
  }
  ASSERT_GE(log.count("energy jump"), 1u);
  EXPECT_LE(log.count("energy jump"), 2u);  // once a frame at most
  for (const std::string& line : log.lines)
    if (line.find("energy jump") != std::string::npos) {
      EXPECT_NE(line.find("frame 0, step "), std::string::npos) << line;
      EXPECT_NE(line.find(": grain "), std::string::npos) << line;
      break;
    }
}

// A cube set 0.1 mm into the one below it (a twentieth of its bounding radius, beyond a
// tenth of the 0.25 that stops a run): the run goes on, and says where, once a frame.
TEST(DemSimulateStage, ADeepOverlapIsWarnedNamingBothGrains) {
  Project p = cubes_on_the_floor();
  AvatarSet avatars;
  for (std::size_t a = 0; a < p.avatars.size(); ++a) {
    const AvatarView v = p.avatars.view(a);
    Vec3 x = p.avatars.center_of_mass[a];
    if (a == 3)
      x = {p.avatars.center_of_mass[0][0], p.avatars.center_of_mass[0][1], 2.9e-3};
    avatars.append(p.avatars.grain_id[a], v.grid_dims, v.grid_spacing, v.grid_origin, v.phi,
                   v.nodes, p.avatars.mass[a], x, p.avatars.principal_inertia[a],
                   p.avatars.orientation[a]);
  }
  p.avatars = std::move(avatars);
  p.grains.centroid[3] = p.avatars.center_of_mass[3];
  MessageLog log;
  (void)run_simulate_stage(p, p.parameters, {}, Progress(&log, {}));
  ASSERT_EQ(log.count("deep overlap"), 1u);
  for (const std::string& line : log.lines)
    if (line.find("deep overlap") != std::string::npos) {
      EXPECT_NE(line.find("frame 0, step 100: a deep overlap: grain "), std::string::npos) << line;
      EXPECT_NE(line.find("grain 1"), std::string::npos) << line;
      EXPECT_NE(line.find("grain 4"), std::string::npos) << line;
      EXPECT_NE(line.find("overlap by 0.1"), std::string::npos) << line;
    }
}

TEST(DemSimulateStage, AProjectWithoutAvatarsIsRefused) {
  Project p = small_project();
  p.avatars = AvatarSet{};
  EXPECT_THROW((void)make_project_model(p, p.parameters), ParameterError);
  Project q = small_project();
  q.parameters.dem.time_step = 1;
  EXPECT_THROW((void)make_project_model(q, q.parameters), ParameterError);
}

}  // namespace
}  // namespace burrow::dem

namespace burrow::analysis {
namespace {

TEST(TunnelForces, SplitsLoadsIntoTunnelSurfaceAndFarGrains) {
  Project p;
  p.grains.resize(5);
  p.grains.centroid = {{0, 0, 0}, {2e-3, 0, 0}, {0, 2.5e-3, 0}, {20e-3, 0, 0}, {6e-3, 0, 0}};
  p.excavation.removal_frame = {1, Excavation::never_removed, Excavation::never_removed,
                                Excavation::never_removed, Excavation::never_removed};
  SimulationFrame before;
  before.frame_index = 0;
  SimulationFrame after;
  after.frame_index = 1;
  after.grain_rows = {1, 2, 3, 4};
  after.position = {p.grains.centroid[1], p.grains.centroid[2], p.grains.centroid[3],
                    p.grains.centroid[4]};
  const auto contact = [](std::uint32_t a, std::uint32_t b, double fz) {
    ContactRecord c;
    c.first = a;
    c.second = b;
    c.force = {0, 0, fz};
    return c;
  };
  after.contacts = {contact(1, 2, 3), contact(3, ContactRecord::wall_contact, -1), contact(4, 3, 2),
                    contact(1, ContactRecord::wall_contact, 1)};
  p.simulation_frames = {before, after};
  const auto frames = tunnel_forces(p, 2.8e-3, 10e-3);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].removed_so_far, 0u);
  EXPECT_EQ(frames[0].surface_grains, 0u);
  EXPECT_TRUE(std::isnan(frames[0].ratio()));
  EXPECT_EQ(frames[1].removed_so_far, 1u);
  EXPECT_EQ(frames[1].surface_grains, 2u);  // grains 1 (2 mm) and 2 (2.5 mm)
  EXPECT_EQ(frames[1].far_grains, 1u);      // grain 3 (20 mm); grain 4 (6 mm) is neither
  EXPECT_DOUBLE_EQ(frames[1].surface_mean_force, (4.0 + 3.0) / 2);
  EXPECT_DOUBLE_EQ(frames[1].far_mean_force, 3.0);
  EXPECT_DOUBLE_EQ(frames[1].ratio(), 3.5 / 3.0);
  // All at z = 0: one height bin, so the depth-matched reference is the far mean.
  EXPECT_EQ(frames[1].depth_matched_grains, 2u);
  EXPECT_DOUBLE_EQ(frames[1].depth_matched_far_force, 3.0);
  EXPECT_DOUBLE_EQ(frames[1].depth_matched_ratio, 3.5 / 3.0);
  // Lift the far grain out of the surface grains' bin: nothing to match them with.
  p.simulation_frames[1].position[2] = {20e-3, 0, 10e-3};
  const auto lifted = tunnel_forces(p, 2.8e-3, 10e-3);
  EXPECT_EQ(lifted[1].far_grains, 1u);
  EXPECT_EQ(lifted[1].depth_matched_grains, 0u);
  EXPECT_TRUE(std::isnan(lifted[1].depth_matched_ratio));
}

}  // namespace
}  // namespace burrow::analysis

namespace burrow::dem {
namespace {

// A sphere of radius r dropped on a floor with a hole of radius R < r comes to rest on
// the hole's rim with its centre √(r² − R²) above the floor; with R > r it falls through.
double rest_height_over_hole(double sphere_radius, double hole_radius, double seconds) {
  auto shapes = std::make_shared<AvatarSet>();
  append_sphere(*shapes, sphere_radius, 2650, fibonacci_directions(3000));
  DemModel model;
  model.shapes = shapes;
  model.add_body(0, 0);
  model.walls = {floor_with_hole_wall({0, 0, 0}, hole_radius)};
  model.time_step = 0.1 * model.stability_time_step();
  model.verlet_skin = 0.1 * sphere_radius;
  DemState state;
  state.resize(1);
  state.position[0] = {0.2 * (sphere_radius - hole_radius), 0, 1.3 * sphere_radius};
  Simulation sim(model, state);
  sim.step(static_cast<std::int64_t>(seconds / model.time_step));
  return sim.state().position[0][2];
}

TEST(DemWalls, SphereRestsOnAHoleRimOrFallsThrough) {
  const double r = 1e-3;
  for (const double hole : {0.4e-3, 0.6e-3, 0.8e-3}) {
    const double expected = std::sqrt(r * r - hole * hole);
    EXPECT_NEAR(rest_height_over_hole(r, hole, 0.15), expected, 0.01 * r) << hole;
  }
  EXPECT_LT(rest_height_over_hole(r, 1.2e-3, 0.1), -2 * r);
}

TEST(DemSilo, NothingPassesAHoleSmallerThanAGrainEverythingAnOpenFloor) {
  SiloOptions o;
  o.fill.grains = 30;
  o.fill.nodes = 80;
  o.fill.max_steps = 120000;
  o.fill.check_interval_steps = 500;
  o.silo_radius_mm = 4;
  // 1 mm: less than the shortest axis of any grain; 8 mm: the whole floor.
  o.hole_diameters_mm = {1.0, 8.0};
  o.discharge_time_s = 0.3;
  const SiloResult r = run_silo(Parameters{}, o);
  ASSERT_EQ(r.runs.size(), 2u);
  EXPECT_EQ(r.runs[0].discharged, 0u);
  EXPECT_TRUE(r.runs[0].arrested);
  EXPECT_EQ(r.runs[1].discharged, 30u);
  EXPECT_FALSE(r.runs[1].arrested);
  o.hole_diameters_mm = {9.0};
  EXPECT_THROW((void)run_silo(Parameters{}, o), ParameterError);
}

}  // namespace
}  // namespace burrow::dem
