// The `rollout` searcher over a learned base (env.rollout.base_policy, policy
// rollout): the policy that computes its own observation
// (agent/learned/viewing_policy.h) flies as the learned policy does on
// Evaluate's observations, with a floor plan too; a clone decides as the
// original from where it was made; gated shut, the rollout flies as its
// learned base; and the errors name the field.
#include <gtest/gtest.h>

#include "agent/learned/learned_policy.h"
#include "agent/learned/viewing_policy.h"
#include "agent/search/baselines.h"
#include "agent/view/drone_view.h"
#include "common/map/map_io.h"
#include "trainer/evaluate.h"
#include "world/world.h"

namespace uavloc {
namespace {

std::vector<Scenario> Rooms() {
  const std::vector<std::string> rows = {
      "##################", "#.......#........#", "#.......#........#", "#................#",
      "#####.#######.####", "#.......#........#", "#.......#........#", "#................#",
      "##################"};
  std::vector<Scenario> out;
  const Cell targets[] = {{6, 14}, {2, 12}, {6, 3}};
  for (int i = 0; i < 3; ++i) {
    Scenario s;
    s.name = s.layout = "rooms" + std::to_string(i);
    s.grid = ParseLayoutRows(rows, s.name);
    s.target = targets[i];
    s.starts = {{1, 1}};
    out.push_back(s);
  }
  return out;
}

// The env of the shipped one-drone model (swarm_imitation.pb: coverage,
// belief and neighbour inputs, 37 wide), which flies as `belief`: it finds
// the targets (27 moves over the three rooms), where a random network soon
// crashes.
proto::EnvConfig Env() {
  proto::EnvConfig env;
  env.set_max_steps(120);
  env.set_coverage_inputs(true);
  env.set_belief_inputs(true);
  env.set_neighbour_inputs(true);
  env.mutable_rollout()->set_sweep_horizon(40);
  env.mutable_rollout()->set_horizon(15);
  return env;
}

const std::string kModel = std::string(UAVLOC_SOURCE_DIR) + "/deploy/models/swarm_imitation.pb";

std::shared_ptr<const nn::Network> ShippedNetwork() {
  return std::make_shared<const nn::Network>(LoadPolicyNetwork(kModel));
}

// Each scenario on its own (the policy flies one env), every path.
std::vector<std::vector<Cell>> Paths(Policy& policy, const proto::EnvConfig& env) {
  std::vector<std::vector<Cell>> out;
  for (const Scenario& s : Rooms()) {
    const EvalReport r = Evaluate(policy, {s}, 1, env, true);
    out.push_back(r.episodes.at(0).paths.at(0));
  }
  return out;
}

size_t Moves(const std::vector<std::vector<Cell>>& paths) {
  size_t n = 0;
  for (const auto& p : paths) n += p.size() - 1;
  return n;
}

TEST(RolloutLearnedBase, TheViewingPolicyFliesAsTheLearnedPolicy) {
  // GIVEN one network as the learned policy (Evaluate builds its inputs) and
  // as the policy that builds its own
  const auto net = ShippedNetwork();
  for (const bool plan : {false, true}) {
    proto::EnvConfig env = Env();
    env.set_floor_plan(plan);
    auto learned = MakeLearnedPolicy(*net, true, 1, "learned", DroneMaskOf(env));
    auto viewing = MakeViewingPolicy(net, env, "viewing");
    // WHEN both fly the same scenarios THEN their paths are the same, move for move
    const auto a = Paths(*learned, env);
    EXPECT_EQ(a, Paths(*viewing, env)) << "floor plan " << plan;
    EXPECT_GT(Moves(a), 15u) << "the network should fly a while";
  }
}

TEST(RolloutLearnedBase, ACloneDecidesAsTheOriginalFromWhereItWasMade) {
  // GIVEN the policy fed 3 real steps of an episode (Evaluate's order: the
  // drone's own view records each reading), then cloned
  const proto::EnvConfig env = Env();
  const std::vector<Scenario> scenarios = Rooms();
  auto original = MakeViewingPolicy(ShippedNetwork(), env, "viewing");
  World world(env);
  world.Reset(scenarios[0], 1, 0);
  DroneView own(env, false);
  own.OnReset(world.readings()[0], 1, 0);
  std::vector<int> action(1);
  auto act = [&](Policy& p, bool start) {
    const DroneContext c{&world.readings()[0], &own.replica(), {}, start, nullptr, {}, {}};
    p.Act(1, 1, std::span(&c, 1), action);
    return action[0];
  };
  std::unique_ptr<Policy> clone;
  std::vector<int> moves, clone_moves;
  for (int step = 0; step < 20 && !world.done(); ++step) {
    if (step == 3) clone = original->Clone();
    moves.push_back(act(*original, step == 0));
    // WHEN the clone decides on the same readings from there
    if (clone) clone_moves.push_back(act(*clone, false));
    world.Step(std::vector<int>{moves.back()});
    own.OnStep(world.readings()[0]);
  }
  ASSERT_NE(clone, nullptr) << "the episode ended before the clone was made";
  EXPECT_GE(clone_moves.size(), 5u);
  // THEN it makes the original's moves
  EXPECT_EQ(clone_moves, std::vector<int>(moves.begin() + 3, moves.end()));
}

TEST(RolloutLearnedBase, GatedShutTheRolloutFliesAsItsLearnedBase) {
  // GIVEN the rollout over a learned base that no move may replace (min_gain)
  EnableLearnedRolloutBase();
  const auto net = ShippedNetwork();
  proto::EnvConfig env = Env();
  env.mutable_rollout()->set_base_policy(kModel);
  env.mutable_rollout()->set_min_gain(1e6f);
  auto rollout = MakeRolloutPolicy(env, 1);
  auto learned = MakeLearnedPolicy(*net, true, 1, "learned", DroneMaskOf(env));
  // WHEN both fly THEN the rollout's paths are the base's (its simulations ran)
  const auto base = Paths(*learned, env);
  EXPECT_EQ(Paths(*rollout, env), base);
  EXPECT_GT(Moves(base), 15u);
}

TEST(RolloutLearnedBase, ErrorsNameTheField) {
  EnableLearnedRolloutBase();
  proto::EnvConfig env = Env();
  auto expect_error = [](auto&& make_and_fly, const std::string& needle) {
    try {
      make_and_fly();
      FAIL() << "expected std::invalid_argument with '" << needle << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  // A file that is not there: the error names the field and the file.
  env.mutable_rollout()->set_base_policy("/nonexistent/student.pb");
  expect_error([&] { MakeRolloutPolicy(env, 1); }, "env.rollout.base_policy: /nonexistent/student.pb");
  // Two drones: a peer's recurrent state is private.
  env.mutable_rollout()->set_base_policy(kModel);
  Scenario two = Rooms()[0];
  two.starts = {{1, 1}, {1, 2}};
  expect_error(
      [&] {
        auto p = MakeRolloutPolicy(env, 1);
        Evaluate(*p, {two}, 2, env);
      },
      "one drone only");
  // A program that registered no loader refuses the config, naming the field.
  SetRolloutBaseLoader(nullptr);
  expect_error([&] { MakeRolloutPolicy(env, 1); },
               "env.rollout.base_policy: '" + kModel + "': this program cannot fly a learned base");
  EnableLearnedRolloutBase();
}

}  // namespace
}  // namespace uavloc
