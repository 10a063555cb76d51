// The `rollout` searcher (agent/search/baseline_rollout.cc, rollout_sim.h): its
// option errors, that it never reads the ground truth (but for the true-walls
// diagnostic, which refuses to fly without it), that threads change
// nothing, that it flies without crashing with each base searcher, that it
// flies as its base where no move saves enough, and after the first hearing
// with sweep_only.
#include <gtest/gtest.h>

#include "agent/search/baselines.h"
#include "common/map/map_io.h"
#include "trainer/evaluate.h"

namespace uavloc {
namespace {

Scenario MakeScenario(const std::string& name, const std::vector<std::string>& rows, Cell target,
                      std::vector<Cell> starts, std::vector<Cell> extra = {}) {
  Scenario s;
  s.name = s.layout = name;
  s.grid = ParseLayoutRows(rows, name);
  s.target = target;
  s.starts = std::move(starts);
  s.extra_targets = std::move(extra);
  return s;
}

std::vector<Scenario> RoomsWithTargets() {
  const std::vector<std::string> rows = {
      "#########################", "#.......#.......#.......#", "#.......#.......#.......#",
      "#.......#...............#", "#...............#.......#", "#.......#.......#.......#",
      "#####.#######.#####.#####", "#.......#.......#.......#", "#.......#...............#",
      "#.......#.......#.......#", "#...............#.......#", "#########################"};
  std::vector<Scenario> out;
  const Cell targets[] = {{9, 21}, {2, 20}, {8, 4}, {4, 12}};
  for (int i = 0; i < 4; ++i) {
    out.push_back(MakeScenario("rooms" + std::to_string(i), rows, targets[i], {{2, 2}, {1, 1}},
                               {{5, 5}, {10, 10}}));
  }
  return out;
}

// An open room: the simulated building (known walls, unknown = free) is the
// true one.
std::vector<Scenario> OpenRoom() {
  const std::vector<std::string> rows(16, std::string(26, '.'));
  std::vector<Scenario> out;
  const Cell targets[] = {{14, 24}, {1, 20}, {12, 3}, {8, 13}, {15, 12}, {3, 9}};
  for (int i = 0; i < 6; ++i)
    out.push_back(MakeScenario("open" + std::to_string(i), rows, targets[i], {{0, 0}, {0, 1}}));
  return out;
}

// Short lookahead: the tests check behaviour, not how far it looks.
proto::EnvConfig Env() {
  proto::EnvConfig env;
  env.set_max_steps(400);
  env.mutable_rollout()->set_sweep_horizon(30);
  env.mutable_rollout()->set_horizon(15);
  return env;
}

// Forwards to a policy with every ground-truth field of the context cleared.
class Blindfold final : public Policy {
 public:
  explicit Blindfold(std::unique_ptr<Policy> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    blind_.assign(ctx.begin(), ctx.end());
    for (DroneContext& c : blind_) c.privileged = nullptr, c.privileged_targets = {};
    inner_->Act(envs, drones, blind_, actions);
  }

 private:
  std::unique_ptr<Policy> inner_;
  std::vector<DroneContext> blind_;
};

// GIVEN out-of-range options or a base that cannot be simulated, WHEN the
// searcher is made, THEN the error names the env.rollout field.
TEST(RolloutSearch, BadOptionsNameTheField) {
  proto::EnvConfig env = Env();
  env.mutable_rollout()->set_samples(0);
  EXPECT_THROW(
      {
        try {
          MakeBaselinePolicy("rollout", env, 1);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("env.rollout.samples"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  // The error names the field and its value, and says what is allowed.
  auto expect_refused = [](const proto::EnvConfig& bad, const std::string& field,
                           const std::string& allowed) {
    try {
      MakeBaselinePolicy("rollout", bad, 1);
      FAIL() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(allowed), std::string::npos) << e.what();
    }
  };
  env = Env();
  env.mutable_rollout()->set_base("frontier");
  expect_refused(env, "env.rollout.base: 'frontier'", "belief or bayes");
  env = Env();
  env.mutable_rollout()->set_wall_prior("rooms");
  expect_refused(env, "env.rollout.wall_prior: 'rooms'", "cells, floor_plan or lines");
}

// GIVEN the drawn-building options (floor plans, one set per episode; sensed
// wall lines extended), WHEN the same rollout flies twice, THEN the paths
// repeat (the seed fixes them) and every episode still succeeds without a crash.
TEST(RolloutSearch, DrawnBuildingOptionsAreSeededAndSucceed) {
  for (const char* prior : {"floor_plan", "lines"}) {
    proto::EnvConfig env = Env();
    env.mutable_rollout()->set_wall_prior(prior);
    env.mutable_rollout()->set_redraw_walls(false);
    env.mutable_rollout()->set_wall_samples(2);
    const auto maps = RoomsWithTargets();
    auto first = MakeBaselinePolicy("rollout", env, 4);
    auto second = MakeBaselinePolicy("rollout", env, 4);
    const EvalReport a = Evaluate(*first, maps, 1, env, true);
    const EvalReport b = Evaluate(*second, maps, 1, env, true);
    for (size_t i = 0; i < maps.size(); ++i)
      EXPECT_EQ(a.episodes[i].paths, b.episodes[i].paths) << prior;
    EXPECT_EQ(a.overall.success_rate, 1.0) << prior;
    EXPECT_EQ(a.overall.crashes_per_episode, 0.0) << prior;
  }
}

// GIVEN the same scenarios, WHEN rollout flies with and without the ground
// truth in its contexts, THEN every path is the same (it never reads it).
TEST(RolloutSearch, NeverReadsTheGroundTruth) {
  const auto maps = RoomsWithTargets();
  auto seeing = MakeBaselinePolicy("rollout", Env(), 3);
  Blindfold blind(MakeBaselinePolicy("rollout", Env(), 3));
  const EvalReport a = Evaluate(*seeing, maps, 2, Env(), true);
  const EvalReport b = Evaluate(blind, maps, 2, Env(), true);
  for (size_t i = 0; i < maps.size(); ++i) EXPECT_EQ(a.episodes[i].paths, b.episodes[i].paths);
}

// GIVEN the true-walls diagnostic, WHEN it flies with the ground truth (uavloc
// eval) THEN every episode succeeds without a crash, and WHEN it flies
// without (a DDS agent) THEN it refuses, naming the option.
TEST(RolloutSearch, TrueWallsDiagnosticNeedsTheGroundTruth) {
  proto::EnvConfig env = Env();
  env.mutable_rollout()->set_diagnostic_true_walls(true);
  const auto maps = RoomsWithTargets();
  auto seeing = MakeBaselinePolicy("rollout", env, 3);
  const EvalReport a = Evaluate(*seeing, maps, 1, env);
  EXPECT_EQ(a.overall.success_rate, 1.0);
  EXPECT_EQ(a.overall.crashes_per_episode, 0.0);
  Blindfold blind(MakeBaselinePolicy("rollout", env, 3));
  try {
    Evaluate(blind, maps, 1, env);
    FAIL() << "diagnostic_true_walls flew without the ground truth";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("env.rollout.diagnostic_true_walls"), std::string::npos)
        << e.what();
  }
}

// GIVEN 1 and 3 worker threads, WHEN both evaluate (sampled placements: the
// radio under bayes), THEN every path is the same.
TEST(RolloutSearch, ThreadsChangeNothing) {
  proto::EnvConfig env = Env();
  env.mutable_radio()->set_enabled(true);
  env.mutable_rollout()->set_samples(4);
  env.mutable_rollout()->set_horizon(15);
  auto one = MakeBaselinePolicy("rollout", env, 5);
  env.mutable_rollout()->set_threads(3);
  auto three = MakeBaselinePolicy("rollout", env, 5);
  const auto maps = RoomsWithTargets();
  const EvalReport a = Evaluate(*one, maps, 2, env, true);
  const EvalReport b = Evaluate(*three, maps, 2, env, true);
  for (size_t i = 0; i < maps.size(); ++i) EXPECT_EQ(a.episodes[i].paths, b.episodes[i].paths);
}

// GIVEN rooms with doors, WHEN rollout flies on belief (DESIGN's signal), on
// bayes with the radio, and on bayes with two targets, 1 and 2 drones, THEN
// every episode succeeds without a crash.
TEST(RolloutSearch, SucceedsWithoutCrashesOnEachBase) {
  for (int mode = 0; mode < 3; ++mode) {
    proto::EnvConfig env = Env();
    env.mutable_rollout()->set_samples(4);
    env.mutable_rollout()->set_horizon(20);
    if (mode == 1) env.mutable_radio()->set_enabled(true);
    if (mode == 2) env.set_targets(2);
    for (int drones : {1, 2}) {
      auto policy = MakeBaselinePolicy("rollout", env, 11);
      const EvalReport r = Evaluate(*policy, RoomsWithTargets(), drones, env);
      EXPECT_EQ(r.overall.success_rate, 1.0) << "mode " << mode << ", " << drones << " drones";
      EXPECT_EQ(r.overall.crashes_per_episode, 0.0) << "mode " << mode << ", " << drones;
    }
  }
}

// GIVEN a min_gain no move can save, WHEN rollout and its base fly 1 and 2
// drones, THEN every path is the base's: the simulations leave the base's
// memory as it was and the base move wins every tie (docs/rollout.md says
// why a smaller min_gain is not yet better than the base on buildings).
TEST(RolloutSearch, FliesAsItsBaseWhenNoMoveSavesEnough) {
  proto::EnvConfig env = Env();
  env.mutable_rollout()->set_min_gain(1e6f);
  for (int drones : {1, 2}) {
    auto rollout = MakeBaselinePolicy("rollout", env, 2);
    auto belief = MakeBaselinePolicy("belief", env, 2);
    const EvalReport r = Evaluate(*rollout, OpenRoom(), drones, env, true);
    const EvalReport b = Evaluate(*belief, OpenRoom(), drones, env, true);
    for (size_t i = 0; i < r.episodes.size(); ++i)
      EXPECT_EQ(r.episodes[i].paths, b.episodes[i].paths) << drones << " drones, episode " << i;
  }
}

// GIVEN targets heard from the start (within the weak radius of the first
// drone), WHEN rollout flies with sweep_only, 1 and 2 drones, THEN every path
// is its base's: no step of these episodes is a sweep. (Without sweep_only
// the lookahead changes some of them: the option is what holds it back.)
TEST(RolloutSearch, SweepOnlyLeavesTheApproachToItsBase) {
  std::vector<Scenario> near = RoomsWithTargets();
  const Cell targets[] = {{4, 5}, {5, 3}, {2, 6}, {1, 5}};
  for (size_t i = 0; i < near.size(); ++i) near[i].target = targets[i], near[i].extra_targets.clear();
  for (bool sweep_only : {true, false}) {
    proto::EnvConfig env = Env();
    env.mutable_rollout()->set_sweep_only(sweep_only);
    env.mutable_rollout()->set_min_gain(0);
    int differ = 0;
    for (int drones : {1, 2}) {
      auto rollout = MakeBaselinePolicy("rollout", env, 4);
      auto belief = MakeBaselinePolicy("belief", env, 4);
      const EvalReport r = Evaluate(*rollout, near, drones, env, true);
      const EvalReport b = Evaluate(*belief, near, drones, env, true);
      for (size_t i = 0; i < r.episodes.size(); ++i) {
        differ += r.episodes[i].paths != b.episodes[i].paths;
        if (sweep_only) {
          EXPECT_EQ(r.episodes[i].paths, b.episodes[i].paths) << drones << " drones, " << i;
        }
      }
    }
    if (!sweep_only) {
      EXPECT_GT(differ, 0) << "the lookahead never changed an approach";
    }
  }
}

// GIVEN rooms known from a floor plan (env.floor_plan), WHEN rollout flies
// without the sweep shortcut (every placement flown to its end), THEN every
// episode still succeeds without a crash, and some path differs from the
// shortcut's: the option really changes how sweeps are priced. And the plan
// itself changes what belief does (it plans around walls it never sensed).
TEST(RolloutSearch, WithoutTheSweepShortcutPlacementsAreFlownToTheEnd) {
  proto::EnvConfig env = Env();
  env.set_floor_plan(true);
  env.mutable_rollout()->set_samples(4);
  env.mutable_rollout()->set_horizon(60);
  env.mutable_rollout()->set_min_gain(0);
  env.mutable_rollout()->set_unknown_wall_rate(0);
  std::vector<std::vector<std::vector<Cell>>> paths;
  for (bool shortcut : {true, false}) {
    env.mutable_rollout()->set_sweep_shortcut(shortcut);
    auto rollout = MakeBaselinePolicy("rollout", env, 5);
    const EvalReport r = Evaluate(*rollout, RoomsWithTargets(), 1, env, true);
    EXPECT_EQ(r.overall.success_rate, 1.0) << "shortcut " << shortcut;
    EXPECT_EQ(r.overall.crashes_per_episode, 0.0) << "shortcut " << shortcut;
    for (const EpisodeResult& e : r.episodes) paths.push_back(e.paths);
  }
  int differ = 0;
  for (size_t i = 0; i < paths.size() / 2; ++i) differ += paths[i] != paths[i + paths.size() / 2];
  EXPECT_GT(differ, 0) << "the shortcut changed no path";
  proto::EnvConfig no_plan = env;
  no_plan.set_floor_plan(false);
  auto belief = MakeBaselinePolicy("belief", env, 5);
  const EvalReport with = Evaluate(*belief, RoomsWithTargets(), 1, env, true);
  const EvalReport without = Evaluate(*belief, RoomsWithTargets(), 1, no_plan, true);
  int plan_differ = 0;
  for (size_t i = 0; i < with.episodes.size(); ++i)
    plan_differ += with.episodes[i].paths != without.episodes[i].paths;
  EXPECT_GT(plan_differ, 0) << "the floor plan changed no path of belief";
}

}  // namespace
}  // namespace uavloc
