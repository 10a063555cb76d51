// Several targets and a moving target in the ground-truth simulator
// (env.targets, env.target_speed; world/world.h), and what evaluation makes of
// them (trainer/evaluate.h: targets found, steps to each).
#include <gtest/gtest.h>

#include <set>

#include "agent/view/drone_view.h"
#include "agent/search/policy.h"
#include "common/map/map_io.h"
#include "common/sensing/signal.h"
#include "trainer/evaluate.h"
#include "world/world.h"

namespace uavloc {
namespace {

Scenario Corridor() {
  // A corridor of 30 cells between walls: drone at col 0, targets at 10 and 25.
  Scenario s;
  s.name = s.layout = "corridor";
  const std::string wall(30, '#'), open(30, '.');
  s.grid = ParseLayoutRows({wall, open, wall}, "corridor");
  s.target = {1, 10};
  s.extra_targets = {{1, 25}};
  s.starts = {{1, 0}};
  return s;
}

proto::EnvConfig Targets(int k) {
  proto::EnvConfig env;
  env.set_targets(k);
  return env;
}

TEST(WorldTargets, EachTargetIsFoundOnceAndSuccessNeedsAll) {
  // GIVEN two targets on a corridor and a drone flying east
  const Scenario s = Corridor();
  World w(Targets(2));
  w.Reset(s, 1, 0);
  const int east[] = {2};
  int localized_steps = 0;
  while (!w.done()) {
    w.Step(east);
    localized_steps += w.readings()[0].localized;
    // THEN before the first find the signal is the first target's
    if (w.targets_found() == 0) {
      EXPECT_FLOAT_EQ(w.readings()[0].signal,
                      SignalStrength(Distance(w.positions()[0], s.target), proto::SignalConfig{}));
    }
  }
  // THEN both are found, each once (localized on exactly two steps), in order
  EXPECT_TRUE(w.success());
  EXPECT_EQ(w.targets_found(), 2);
  EXPECT_EQ(localized_steps, 2);
  ASSERT_EQ(w.found_step().size(), 2u);
  EXPECT_EQ(w.found_step()[0], 7);   // near range 1.5 / line of sight 3: col 7 sees col 10
  EXPECT_EQ(w.found_step()[1], 22);  // col 22 sees col 25
  EXPECT_EQ(w.step(), 22);
}

TEST(WorldTargets, TheReadingIsTheStrongestTargetNotYetFound) {
  // GIVEN the drone right after finding target 0 (col 10), target 1 at col 25
  const Scenario s = Corridor();
  World w(Targets(2));
  w.Reset(s, 1, 0);
  const int east[] = {2};
  while (w.targets_found() == 0) w.Step(east);
  // THEN the found target no longer counts, though it is nearer
  const double to_second = Distance(w.positions()[0], s.extra_targets[0]);
  EXPECT_FLOAT_EQ(w.readings()[0].signal, SignalStrength(to_second, proto::SignalConfig{}));
  EXPECT_FALSE(w.done());
}

TEST(WorldTargets, TooFewTargetsInTheScenarioIsAClearError) {
  Scenario s = Corridor();
  s.extra_targets.clear();
  World w(Targets(3));
  try {
    w.Reset(s, 1, 0);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("env.targets is 3 but the scenario has 1"),
              std::string::npos)
        << e.what();
  }
}

TEST(WorldTargets, AMovingTargetWalksOnFreeCellsSeededByScenarioAndEpisode) {
  Scenario s;
  s.name = s.layout = "room";
  // The drone paces at the west end, far from the target's walk in the east.
  s.grid = ParseLayoutRows({"....................", "............##......",
                            "............##......", "....................",
                            "...................."},
                           "room");
  s.target = {3, 16};
  s.starts = {{0, 0}};
  proto::EnvConfig env;
  env.set_target_speed(0.5f);
  auto walk = [&](int64_t episode) {
    World w(env);
    w.Reset(s, 1, episode);
    std::vector<Cell> cells;
    const int stay[] = {4, 0};  // S then N: the drone paces at the left edge
    for (int t = 0; t < 40 && !w.done(); ++t) {
      w.Step(std::span<const int>(&stay[t % 2], 1));
      cells.push_back(w.target_cells()[0]);
    }
    return cells;
  };
  const std::vector<Cell> a = walk(0), b = walk(0), c = walk(1);
  // THEN the same (scenario, episode) walks the same way, another episode not
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  std::set<std::pair<int, int>> seen;
  Cell prev = s.target;
  int moved = 0;
  for (Cell p : a) {
    // THEN every position is free and at most one move from the last
    EXPECT_TRUE(s.grid.IsFree(p));
    EXPECT_LE(Chebyshev(p, prev), 1);
    moved += !(p == prev);
    seen.insert({p.row, p.col});
    prev = p;
  }
  // THEN it moves on about half the steps (speed 0.5; 40 draws)
  EXPECT_GT(moved, 10);
  EXPECT_LT(moved, 30);
  EXPECT_GT(seen.size(), 3u);
}

TEST(WorldTargets, EvaluationReportsTargetsFoundAndStepsToEach) {
  // GIVEN the oracle on the two-target corridor
  const std::vector<Scenario> suite = {Corridor()};
  const proto::EnvConfig env = Targets(2);
  auto oracle = MakeBaselinePolicy("oracle", env, 1);
  const EvalReport r = Evaluate(*oracle, suite, 1, env);
  // THEN it finds both (the nearest first) and the report says when
  ASSERT_EQ(r.episodes.size(), 1u);
  EXPECT_TRUE(r.episodes[0].success);
  EXPECT_EQ(r.episodes[0].targets, 2);
  EXPECT_EQ(r.episodes[0].found_steps, (std::vector<int>{7, 22}));
  EXPECT_EQ(r.overall.targets, 2);
  EXPECT_DOUBLE_EQ(r.overall.targets_found, 2.0);
  ASSERT_EQ(r.overall.steps_to_find.size(), 2u);
  EXPECT_DOUBLE_EQ(r.overall.steps_to_find[1], 22.0);
}

TEST(WorldTargets, TheFinderIsPaidTheSuccessRewardForEachTarget) {
  // GIVEN a drone's view and the readings of the corridor run
  const Scenario s = Corridor();
  const proto::EnvConfig env = Targets(2);
  World w(env);
  w.Reset(s, 1, 0);
  DroneView view(env, false);
  view.OnReset(w.readings()[0], 1, 0);
  const int east[] = {2};
  std::vector<float> paid;
  while (!w.done()) {
    w.Step(east);
    if (w.readings()[0].localized) paid.push_back(view.OnStep(w.readings()[0]));
    else view.OnStep(w.readings()[0]);
  }
  // THEN each find pays exactly reward.success
  EXPECT_EQ(paid, (std::vector<float>{env.reward().success(), env.reward().success()}));
}

}  // namespace
}  // namespace uavloc
