// Sleeping grains (SleepLaw): a settled packing sleeps, reaches the equilibrium it reaches
// awake, wakes where grains are removed, and stays deterministic and exactly resumable.

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "burrow/dem/simulate_stage.h"
#include "burrow/dem/simulation.h"
#include "burrow/error.h"
#include "dem_drop.h"

namespace burrow::dem {
namespace {

const double tolerance = DemParameters{}.unbalanced_force_tolerance;

/// The sleeping law a user gets with dem.sleep_velocity = 10⁻⁴ m/s (sleeping is an option;
/// the paper's protocol, the default, never sleeps).
SleepLaw chosen_sleep_law() {
  DemParameters d;
  d.sleep_velocity = 1e-4;
  return sleep_law(d);
}

/// The shared drop, sleeping (or not) as the simulate stage does with sleeping chosen.
struct Drop : test_scenes::Drop {
  explicit Drop(bool sleeping) {
    if (sleeping)
      model.sleep = chosen_sleep_law();
  }
};

std::int64_t run_to_rest(Simulation& sim, std::int64_t max_steps) {
  return test_scenes::run_to_rest(sim, max_steps, tolerance);
}

Simulation from_settled(bool sleeping) {
  std::stringstream in(test_scenes::settled_drop(tolerance));
  return Simulation::load(Drop(sleeping).model, in);
}

/// The same engine state on a model that never sleeps: every contact computed afresh.
Simulation woken(const Simulation& sim) {
  std::stringstream saved;
  sim.save(saved);
  return Simulation::load(Drop(false).model, saved);
}

using test_scenes::distance;
using test_scenes::largest_distance;

TEST(DemSleep, AtRestGrainsSleepAndTheForcesTheyKeepAreTheForcesRecomputed) {
  Simulation awake = from_settled(false), sleeping = from_settled(true);
  awake.step(20'000);
  sleeping.step(20'000);
  EXPECT_EQ(awake.statistics().sleeping_bodies, 0u);
  EXPECT_GE(sleeping.statistics().sleeping_bodies, 30u);
  EXPECT_LT(sleeping.statistics().unbalanced_force_ratio, tolerance);
  // Every kept contact result, computed again from the state, still balances the grains.
  Simulation recomputed = woken(sleeping);
  recomputed.step(1);
  EXPECT_LT(recomputed.statistics().unbalanced_force_ratio, tolerance);
  EXPECT_EQ(recomputed.statistics().contacts, sleeping.statistics().contacts);
  // And sleeping did not move the packing away from where it rests awake: 1 % of a
  // semi-axis.
  EXPECT_LT(largest_distance(awake.state(), sleeping.state()), 10e-6);
}

TEST(DemSleep, RemovingAGrainWakesItsNeighboursAndTheyFindANewRest) {
  Simulation sim = from_settled(true);
  sim.step(20'000);
  const DemState before = sim.state();
  ASSERT_GE(sim.statistics().sleeping_bodies, 30u);
  const std::uint32_t gone[] = {test_scenes::supporting_grain(before)};
  Simulation awake = woken(sim);
  sim.remove_bodies(gone);
  awake.remove_bodies(gone);
  sim.step(1);
  const std::size_t still_asleep = sim.statistics().sleeping_bodies;
  EXPECT_LT(still_asleep, before.size() - 2) << "its neighbours woke";
  ASSERT_GT(run_to_rest(sim, 200'000), 0);
  ASSERT_GT(run_to_rest(awake, 200'000), 0);
  double moved = 0;
  for (std::size_t i = 0; i < before.size(); ++i)
    if (sim.state().alive[i])
      moved = std::max(moved, distance(sim.state().position[i], before.position[i]));
  EXPECT_GT(moved, 50e-6) << "the grains above fell into the hole";
  EXPECT_LT(largest_distance(sim.state(), awake.state()), 0.2 * moved);
}

DemState run_sleeping(int threads, std::int64_t steps) {
  tbb::task_arena arena(threads);
  return arena.execute([&] {
    Simulation sim = from_settled(true);
    sim.step(steps);
    EXPECT_GT(sim.statistics().sleeping_bodies, 0u);  // the test means something
    return sim.state();
  });
}

TEST(DemSleep, SleepingRunsAreBitIdenticalForAnyThreadCount) {
  EXPECT_TRUE(run_sleeping(1, 10'000) == run_sleeping(2, 10'000));
}

TEST(DemSleep, ResumingACheckpointWithSleepingGrainsContinuesExactly) {
  Simulation straight = from_settled(true);
  straight.step(10'000);
  Simulation first = from_settled(true);
  first.step(5'000);
  ASSERT_GT(first.statistics().sleeping_bodies, 0u);
  std::stringstream saved;
  first.save(saved);
  Simulation resumed = Simulation::load(Drop(true).model, saved);
  resumed.step(5'000);
  EXPECT_TRUE(resumed.state() == straight.state());
  EXPECT_TRUE(resumed.frame(1) == straight.frame(1));
}

TEST(DemSleep, ANegativeSleepSpeedIsRefused) {
  Drop d(true);
  d.model.sleep.velocity = -1;
  EXPECT_THROW(Simulation(d.model, d.state), ParameterError);
}

}  // namespace
}  // namespace burrow::dem
