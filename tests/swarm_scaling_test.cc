// Swarms past eight drones and the drone-cell mask (issue 14, items 2 and 4):
// a 16-drone world steps, the obstacle sensor reports adjacent drones, and
// env.mask_drone_cells keeps a learned drone out of a cell another drone holds
// in both runtimes' step code (LearnedPolicy for `uavloc eval`, DroneSteps for
// training and the DDS agents).
#include <gtest/gtest.h>

#include "agent/mask/drone_mask.h"
#include "agent/learned/drone_steps.h"
#include "agent/learned/learned_policy.h"
#include "common/map/map_io.h"
#include "common/nn/network.h"
#include "trainer/evaluate.h"
#include "world/suites.h"
#include "world/world.h"

namespace uavloc {
namespace {

constexpr int kN = 0, kE = 2, kS = 4;

Scenario Open(int rows, int cols, Cell target, std::vector<Cell> starts) {
  Scenario s;
  s.name = s.layout = "open";
  s.grid = ParseLayoutRows(std::vector<std::string>(size_t(rows), std::string(size_t(cols), '.')),
                           "open");
  s.target = target;
  s.starts = std::move(starts);
  return s;
}

TEST(SwarmScaling, SixteenDroneWorldSteps) {
  // GIVEN 16 drones side by side on row 10 of an open 20 x 20 map
  std::vector<Cell> starts;
  for (int d = 0; d < 16; ++d) starts.push_back({10, 2 + d});
  const Scenario s = Open(20, 20, {19, 19}, starts);
  World w(proto::EnvConfig{});
  w.Reset(s, 16, 0);
  ASSERT_EQ(w.readings().size(), 16u);
  // WHEN every drone moves north five times
  for (int t = 0; t < 5; ++t) w.Step(std::vector<int>(16, kN));
  // THEN all fly, none crashed, each five rows up, and the row's neighbours are sensed
  EXPECT_EQ(w.crashes(), 0);
  for (int d = 0; d < 16; ++d) {
    const SensorReading& r = w.readings()[size_t(d)];
    EXPECT_TRUE(r.active) << d;
    EXPECT_EQ(r.position, (Cell{5, 2 + d})) << d;
    EXPECT_EQ(r.drone[kE], d < 15) << d;
    EXPECT_EQ(r.drone[6], d > 0) << d;  // W
    EXPECT_EQ(r.drone[kN] + r.drone[kS], 0) << d;
  }
}

TEST(SwarmScaling, ObstacleSensorReportsAdjacentDronesInActionOrder) {
  // GIVEN a drone in the centre and one peer in each direction in turn
  for (int a = 0; a < kNumActions; ++a) {
    const Cell c{4, 4};
    const Scenario s = Open(9, 9, {0, 0}, {c, Moved(c, a), {8, 8}});
    World w(proto::EnvConfig{});
    w.Reset(s, 3, 0);
    // THEN exactly that direction is flagged, the far drone is not, nor obstacles
    for (int k = 0; k < kNumActions; ++k) {
      EXPECT_EQ(w.readings()[0].drone[size_t(k)], k == a) << kMoveName[a] << " " << kMoveName[k];
      EXPECT_EQ(w.readings()[0].obstacle[size_t(k)], 0);
    }
  }
}

TEST(SwarmScaling, ShieldKeepsFreeMovesAndReplacesDroneCells) {
  float logits[8] = {0, 1, 5, 4, 3, 0, 0, 0};  // E, then SE, then S
  SensorReading r;
  r.position = {4, 4};
  MapReplica replica;
  replica.Reset(9, 9, 2, 0, 0);
  auto shield = [&](int picked) {
    return ShieldMove(logits, MoveRisks(r, replica, DroneMask::kSensed), picked);
  };
  // GIVEN no drone around THEN the pick stands
  EXPECT_EQ(shield(kE), kE);
  // GIVEN a drone east THEN the best other move (SE) replaces E
  r.drone[kE] = 1;
  EXPECT_EQ(shield(kE), 3);
  // AND a picked move elsewhere is never changed
  EXPECT_EQ(shield(kN), kN);
  // GIVEN SE is an obstacle too THEN the next one (S) is taken
  r.obstacle[3] = 1;
  EXPECT_EQ(shield(kE), kS);
  // GIVEN every move blocked THEN the pick stands (nothing better is known)
  r.obstacle.fill(1);
  EXPECT_EQ(shield(kE), kE);
}

// A network whose every row's logits are `bias` (all weights 0).
nn::Network BiasedNetwork(int obs_dim, const std::array<float, 8>& bias) {
  nn::Network net({.obs_dim = obs_dim, .lstm_hidden = 4, .head_hidden = 4});
  for (const nn::ParamSpec& p : net.Parameters()) {
    if (p.name == "actor.2.bias")
      for (int k = 0; k < 8; ++k) net.params()[p.offset + k] = bias[size_t(k)];
  }
  return net;
}

TEST(SwarmScaling, MaskDroneCellsAvoidsTheCellAPeerHolds) {
  // GIVEN drone 0 right west of drone 1 and a policy that always prefers E, then S
  const Scenario s = Open(5, 12, {4, 11}, {{2, 2}, {2, 3}});
  const nn::Network net = BiasedNetwork(21, {0, 0, 2, 0, 1, 0, 0, 0});
  proto::EnvConfig env;
  env.set_max_steps(3);
  for (const bool mask : {false, true}) {
    env.set_mask_drone_cells(mask);
    auto policy = MakeLearnedPolicy(net, true, 1, "east", DroneMaskOf(env));
    // WHEN evaluated
    const EvalReport r = Evaluate(*policy, {s}, 2, env);
    // THEN without the mask drone 0 flies into drone 1 (lower ids move first);
    // with it drone 0 turns south and nobody crashes
    EXPECT_EQ(r.episodes[0].crashes, mask ? 0 : 1) << "mask " << mask;
  }
}

TEST(SwarmScaling, DroneStepsShieldsTheMoveButRecordsThePick) {
  // GIVEN the training step code with the mask, and a reading with a drone east
  const nn::Network net = BiasedNetwork(21, {0, 0, 2, 0, 1, 0, 0, 0});
  proto::EnvConfig env;
  DroneView view(env, true);
  SensorReading first;
  first.position = {2, 2};
  first.map_rows = 5;
  first.map_cols = 12;
  first.drone[kE] = 1;
  view.OnReset(first, 2, 0);
  for (const bool mask : {false, true}) {
    DroneSteps steps(proto::LearnerConfig{}, 1, 21, mask ? DroneMask::kSensed : DroneMask::kOff);
    steps.ResetState(net.config());
    steps.Start(0, view, first);
    Rollout rollout(1, 1, 1, 21, net.config());
    // WHEN it acts (argmax)
    steps.Act(net, nullptr, &rollout, 0);
    // THEN the world gets S with the mask, E without; the rollout keeps E
    EXPECT_EQ(steps.actions()[0], mask ? kS : kE) << "mask " << mask;
    EXPECT_EQ(rollout.action(0)[0], kE) << "mask " << mask;
  }
}

TEST(SwarmScaling, BeliefRunsSixteenDronesOnTestLarge) {
  // GIVEN two test-large scenarios with 16 starts (8 placed, 8 added near the first)
  SuiteOptions o;
  o.min_starts = 16;
  std::vector<Scenario> all = LoadSuite("test-large", o);
  const std::vector<Scenario> two(all.begin(), all.begin() + 2);
  auto belief = MakeBaselinePolicy("belief", proto::EnvConfig{}, 1);
  // WHEN the swarm searches THEN it localizes both targets
  const EvalReport r = Evaluate(*belief, two, 16, proto::EnvConfig{});
  EXPECT_EQ(r.overall.successes, 2);
}

}  // namespace
}  // namespace uavloc
