// FIRE relaxation (FireLaw): it finds the rest the damped dynamics finds, after a removal
// as from a drop, in fewer steps, balancing the weight on the walls, and stays
// deterministic and exactly resumable; and the windowed balance that simulate checks.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <utility>

#include "burrow/dem/shapes.h"
#include "burrow/dem/simulation.h"
#include "burrow/error.h"
#include "burrow/params/parameters.h"
#include "dem_drop.h"

namespace burrow::dem {
namespace {

const double tolerance = DemParameters{}.unbalanced_force_tolerance;

DemModel drop_model(bool fire) {
  test_scenes::Drop d;
  d.model.fire.enabled = fire;
  return d.model;
}

Simulation from_settled(bool fire) {
  std::stringstream in(test_scenes::settled_drop(tolerance));
  Simulation sim = Simulation::load(drop_model(fire), in);
  if (fire)
    sim.set_fire_active(true);  // the settled drop was saved by the damped dynamics
  return sim;
}

using test_scenes::supporting_grain;

/// The weight of the alive bodies and what the walls carry of it (N, upward).
std::pair<double, double> weight_and_wall_support(const Simulation& sim) {
  double weight = 0, carried = 0;
  for (std::size_t i = 0; i < sim.model().size(); ++i)
    if (sim.state().alive[i])
      weight += -sim.model().mass[i] * sim.model().gravity[2];
  for (const ContactRecord& c : sim.frame(0).contacts)
    if (c.second == ContactRecord::wall_contact)
      carried += c.force[2];
  return {weight, carried};
}

// After a removal FIRE finds a rest, not necessarily the damped run's: with friction and
// bonds the rest depends on the way there. With the continuous level-set normal, one
// grain (of 39) that the damped run's momentum carries 1.7 mm down into the hole is
// caught 0.4 mm down under FIRE, which stops every overshoot; the others rest within
// 0.04 mm of the damped rest. So what is asserted is the rest itself.
TEST(DemFire, AfterARemovalTheGrainsComeToRestInFewerStepsThanTheDampedRun) {
  Simulation damped = from_settled(false);
  Simulation fire = from_settled(true);
  const DemState before = damped.state();
  const std::uint32_t gone[] = {supporting_grain(before)};
  damped.remove_bodies(gone);
  fire.remove_bodies(gone);
  const std::int64_t damped_steps = test_scenes::run_to_rest(damped, 300'000, tolerance);
  const std::int64_t fire_steps = test_scenes::run_to_rest(fire, 300'000, tolerance);
  ASSERT_GT(damped_steps, 0);
  ASSERT_GT(fire_steps, 0);
  // The drop's grains fall into the hole, a real rearrangement: FIRE saves less here than
  // on a packing that only settles (performance.md has both).
  EXPECT_LT(fire_steps, damped_steps) << fire_steps << " against " << damped_steps;
  EXPECT_GT(test_scenes::largest_distance(fire.state(), before), 50e-6)
      << "the grains above fell into the hole";
  // A rest, not a pause: the walls carry the whole weight.
  const auto [weight, carried] = weight_and_wall_support(fire);
  EXPECT_NEAR(carried, weight, 0.02 * weight);
}

TEST(DemFire, TheDropComesToRestOnWallsThatCarryItsWeight) {
  test_scenes::Drop d;
  d.model.fire.enabled = true;
  Simulation sim(d.model, d.state);
  ASSERT_GT(test_scenes::run_to_rest(sim, 300'000, tolerance), 0);
  // At rest the walls carry the whole weight: an equilibrium, not a pause in flight.
  const auto [weight, carried] = weight_and_wall_support(sim);
  EXPECT_NEAR(carried, weight, 0.02 * weight);
}

DemState run_fire(int threads, std::int64_t steps) {
  tbb::task_arena arena(threads);
  return arena.execute([&] {
    Simulation sim = from_settled(true);
    const std::uint32_t gone[] = {supporting_grain(sim.state())};
    sim.remove_bodies(gone);
    sim.step(steps);
    return sim.state();
  });
}

TEST(DemFire, RunsAreBitIdenticalForAnyThreadCount) {
  EXPECT_TRUE(run_fire(1, 3'000) == run_fire(2, 3'000));
}

TEST(DemFire, ResumingACheckpointContinuesExactly) {
  const auto removed = [] {
    Simulation sim = from_settled(true);
    const std::uint32_t gone[] = {supporting_grain(sim.state())};
    sim.remove_bodies(gone);
    return sim;
  };
  Simulation straight = removed();
  straight.step(3'000);
  Simulation first = removed();
  first.step(1'550);  // mid-way through a run of positive power, the step grown
  std::stringstream saved;
  first.save(saved);
  Simulation resumed = Simulation::load(drop_model(true), saved);
  resumed.step(1'450);
  EXPECT_TRUE(resumed.state() == straight.state());
  EXPECT_TRUE(resumed.frame(1) == straight.frame(1));
}

// A sphere let go at half its resting depth on a plane, without damping, bounces on its
// node springs for ever: at every step it is unbalanced, on average nearly not. Exactly:
// the leapfrog's velocity changes by dt F/m a step, so the window's mean net force is
// m Δv / T, and its mean contact force the weight plus that.
TEST(DemFire, TheWindowRatioIsTheMeanForceOfAnOscillationAroundRest) {
  auto shapes = std::make_shared<AvatarSet>();
  const double radius = 1e-3;
  const std::size_t nodes = 500;
  append_sphere(*shapes, radius, 2650, fibonacci_directions(nodes));
  DemModel model;
  model.shapes = shapes;
  model.add_body(0, 0);
  model.walls = {plane_wall({0, 0, 0}, {0, 0, 1})};
  model.contact.normal_stiffness = 0.2;
  model.contact.shear_stiffness = 0.16;
  model.contact.restitution = 1;  // no dashpot
  model.global_damping = 0;
  model.time_step = 1e-4;
  model.verlet_skin = 0.2 * radius;
  const double m = model.mass[0], weight = 9.81 * m;
  const double rest_depth = std::sqrt(4 * radius * weight / (0.2 * double(nodes)));
  DemState state;
  state.resize(1);
  state.position[0] = {0, 0, radius - 0.5 * rest_depth};  // always in contact
  Simulation sim(model, state);
  sim.step(100);
  sim.restart_force_window();
  const Vec3 v_start = sim.state().velocity[0];
  double largest = 0;
  const int steps = 5'000;
  for (int k = 0; k < steps; ++k) {
    sim.step();
    largest = std::max(largest, sim.statistics().unbalanced_force_ratio);
  }
  const Vec3& v_end = sim.state().velocity[0];
  const Vec3 dv{v_end[0] - v_start[0], v_end[1] - v_start[1], v_end[2] - v_start[2]};
  const double window = steps * model.time_step;
  const double expected =
      m * std::hypot(dv[0], dv[1], dv[2]) / window / (weight + m * dv[2] / window);
  EXPECT_GT(largest, 0.3);  // it bounces: the plane pushes from half to one and a half weights
  EXPECT_NEAR(sim.statistics().window_unbalanced_force_ratio, expected, 1e-6 * largest);
  EXPECT_LT(sim.statistics().window_unbalanced_force_ratio, 0.05 * largest);
  sim.restart_force_window();
  sim.step();
  EXPECT_DOUBLE_EQ(sim.statistics().window_unbalanced_force_ratio,
                   sim.statistics().unbalanced_force_ratio);
}

// simulate hands a stalled frame over to the damped dynamics: switched off, FIRE's model
// must step exactly as the damped model does.
TEST(DemFire, SwitchedOffItStepsExactlyAsTheDampedDynamics) {
  Simulation damped = from_settled(false);
  Simulation fire = from_settled(true);
  ASSERT_TRUE(fire.fire_active());
  fire.step(500);
  fire.set_fire_active(false);
  std::stringstream saved;
  fire.save(saved);
  Simulation same = Simulation::load(drop_model(false), saved);
  fire.step(2'000);
  same.step(2'000);
  EXPECT_TRUE(fire.state() == same.state());
  EXPECT_THROW(damped.set_fire_active(true), ParameterError);
}

// simulate judges a stall by FIRE's step (docs/algorithms.md): each step it is kept,
// grown by `step_growth` up to the model's, or cut by `step_shrink` down to its floor.
TEST(DemFire, ItsStepGrowsToTheModelsAndHalvesWhenThePowerTurns) {
  Simulation sim = from_settled(true);
  const FireLaw& law = sim.model().fire;
  const double dt = sim.model().time_step, floor = law.min_step_fraction * dt;
  ASSERT_DOUBLE_EQ(sim.step_size(), dt);
  const std::uint32_t gone[] = {supporting_grain(sim.state())};
  sim.remove_bodies(gone);
  std::int64_t grown = 0, cut = 0;
  double previous = sim.step_size();
  for (int k = 0; k < 30'000 && (cut == 0 || grown == 0); ++k) {
    sim.step();
    const double now = sim.step_size();
    ASSERT_GE(now, floor) << "step " << k;
    ASSERT_LE(now, dt) << "step " << k;
    const bool kept = now == previous;
    const bool grew = now == std::min(previous * law.step_growth, dt) && now > previous;
    const bool shrank = now == std::max(previous * law.step_shrink, floor) && now < previous;
    ASSERT_TRUE(kept || grew || shrank) << "step " << k << ": " << previous << " -> " << now;
    grown += grew ? 1 : 0;
    cut += shrank ? 1 : 0;
    previous = now;
  }
  EXPECT_GT(cut, 0);  // the grains falling into the gap overshoot now and then
  EXPECT_GT(grown, 0);
  sim.set_fire_active(false);
  EXPECT_DOUBLE_EQ(sim.step_size(), dt);
}

TEST(DemFire, AMixingShareOutsideZeroToOneIsRefused) {
  test_scenes::Drop d;
  d.model.fire.enabled = true;
  d.model.fire.mixing_start = 1.5;
  EXPECT_THROW(Simulation(d.model, d.state), ParameterError);
}

}  // namespace
}  // namespace burrow::dem
