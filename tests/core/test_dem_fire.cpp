// FIRE relaxation (FireLaw): it finds the rest the damped dynamics finds, after a removal
// as from a drop, in far fewer steps, balancing the weight on the walls, and stays
// deterministic and exactly resumable.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <sstream>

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
  return Simulation::load(drop_model(fire), in);
}

double distance(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

// The bottom-layer grain nearest the axis: the grains on it lose their support.
std::uint32_t supporting_grain(const DemState& s) {
  const auto depth = [&](std::uint32_t i) {
    return s.position[i][2] + 0.3 * std::hypot(s.position[i][0], s.position[i][1]);
  };
  std::uint32_t victim = 0;
  for (std::uint32_t i = 1; i < s.size(); ++i)
    if (depth(i) < depth(victim))
      victim = i;
  return victim;
}

TEST(DemFire, AfterARemovalTheGrainsFindTheRestTheDampedRunFindsInAFractionOfTheSteps) {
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
  EXPECT_LT(fire_steps * 4, damped_steps) << fire_steps << " against " << damped_steps;
  double moved = 0, apart = 0;
  for (std::size_t i = 0; i < before.size(); ++i) {
    if (!damped.state().alive[i])
      continue;
    moved = std::max(moved, distance(damped.state().position[i], before.position[i]));
    apart = std::max(apart, distance(damped.state().position[i], fire.state().position[i]));
  }
  EXPECT_GT(moved, 50e-6) << "the grains above fell into the hole";
  EXPECT_LT(apart, 0.2 * moved);
}

TEST(DemFire, TheDropComesToRestOnWallsThatCarryItsWeight) {
  test_scenes::Drop d;
  d.model.fire.enabled = true;
  Simulation sim(d.model, d.state);
  ASSERT_GT(test_scenes::run_to_rest(sim, 300'000, tolerance), 0);
  EXPECT_GT(sim.statistics().contacts, 40u);  // a packing, not grains in flight
  // At rest the walls carry the whole weight: an equilibrium, not a pause.
  double weight = 0, carried = 0;
  for (std::size_t i = 0; i < d.model.size(); ++i)
    weight += -d.model.mass[i] * d.model.gravity[2];
  for (const ContactRecord& c : sim.frame(0).contacts)
    if (c.second == ContactRecord::wall_contact)
      carried += c.force[2];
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

TEST(DemFire, AMixingShareOutsideZeroToOneIsRefused) {
  test_scenes::Drop d;
  d.model.fire.enabled = true;
  d.model.fire.mixing_start = 1.5;
  EXPECT_THROW(Simulation(d.model, d.state), ParameterError);
}

}  // namespace
}  // namespace burrow::dem
