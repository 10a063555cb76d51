// env.mask_peer_moves (issue 14, item 2): what a drone can know for certain
// about its peers' moves. The position register of MapReplica carries each
// peer's cell after a step; MoveRisks turns it and the obstacle sensor into
// certain / possible / safe moves; ShieldMove picks the least risky one. The
// crash kinds, one scenario each: tests/crash_kinds_test.cc.
#include <gtest/gtest.h>

#include "agent/learned/drone_steps.h"
#include "tests/drone_mask_harness.h"

namespace uavloc {
namespace {

using namespace testing;  // NOLINT: the harness of this test only

TEST(DroneMask, PositionRegisterTakesTheLaterStepAndKnowsOnlyThatStep) {
  // GIVEN drone 1's replica recording its cell after steps 3 and 4
  MapReplica peer, r;
  peer.Reset(5, 5, 2, 1, 0);
  r.Reset(5, 5, 2, 0, 0);
  MapDelta d3, d4;
  peer.RecordPosition({1, 1}, 3);
  peer.TakeDelta(&d3, false);
  peer.RecordPosition({1, 2}, 4);
  peer.TakeDelta(&d4, true);
  // WHEN drone 0 merges them out of order, twice
  ASSERT_TRUE(r.Merge(d4));
  ASSERT_TRUE(r.Merge(d3));
  ASSERT_TRUE(r.Merge(d4));
  // THEN it knows the step-4 cell for step 4 only, and nothing of drone 0 it did not record
  Cell c;
  ASSERT_TRUE(r.PositionAt(1, 4, &c));
  EXPECT_EQ(c, (Cell{1, 2}));
  EXPECT_FALSE(r.PositionAt(1, 3, &c));
  EXPECT_FALSE(r.PositionAt(1, 5, &c));
  EXPECT_FALSE(r.PositionAt(0, 4, &c));
  // AND a position off the map is refused with the whole delta
  MapDelta bad = d4;
  bad.step = 9;
  bad.position = 25;
  EXPECT_FALSE(r.Merge(bad));
  EXPECT_FALSE(r.PositionAt(1, 9, &c));
}

TEST(DroneMask, PeerMovesKnowsHigherIdsStayAndLowerIdsMayComeFirst) {
  // GIVEN drone 1 with drone 2 (higher) east and drone 0 (lower) two cells north
  const Scenario s = Plan({".....", ".....", ".....", ".....", "....."}, {{0, 1}, {2, 1}, {2, 2}});
  Swarm swarm(s, 3, DroneMask::kPeerMoves);
  const MoveRisk r = swarm.Risk(1);
  // THEN E is a certain crash, the three northern cells are possible, the rest safe
  EXPECT_EQ(r[kE], kCertainCrash);
  EXPECT_TRUE(Possible(r[kNW]));
  EXPECT_TRUE(Possible(r[kN]));
  EXPECT_TRUE(Possible(r[kNE]));
  EXPECT_EQ(r[kS] + r[kSE] + r[kSW] + r[kW], 0);
  // AND the sensed-only mask sees neither the id of drone 2 nor drone 0 at all
  const MoveRisk sensed = MoveRisks(swarm.world.readings()[1], swarm.views[1].replica(),
                                    DroneMask::kSensed);
  EXPECT_EQ(sensed[kE], kCertainCrash);
  EXPECT_EQ(sensed[kN] + sensed[kNW] + sensed[kNE], 0);
}

// env.mask_seal_corridors: drone 0, inside a one-cell-wide corridor whose far
// end nobody has sensed, moves on; drone 1 following into the cell it leaves
// would seal it in, should the corridor end there.
TEST(DroneMask, CorridorsThatMayEndScoreAFollowerAsAPossibleSeal) {
  // GIVEN drone 0 in the corridor (column 5) and drone 1 at its mouth
  const Scenario s = Plan({"#####.#", "#####.#", "#####.#", ".......", "......."},
                          {{2, 5}, {3, 5}});
  Swarm plain(s, 2, DroneMask::kPeerMoves), corridors(s, 2, DroneMask::kPeerMovesCorridors);
  const MoveRisk off = plain.Risk(1), on = corridors.Risk(1);
  // THEN without the option following is safe; with it, a possible seal
  EXPECT_EQ(off[kN], 0);
  EXPECT_TRUE(Possible(on[kN]));
  // AND a policy that picks N is steered to a safe move only with the option
  std::array<float, kNumActions> logits{};
  logits[kN] = 1.f;
  EXPECT_EQ(ShieldMove(logits.data(), off, kN), kN);
  const int moved = ShieldMove(logits.data(), on, kN);
  EXPECT_NE(moved, kN);
  EXPECT_EQ(on[size_t(moved)], 0);
}

TEST(DroneMask, SensedDroneWithoutADeltaCountsAsLowerId) {
  // GIVEN drone 1 with a sensed drone east whose MapDelta never arrived
  SensorReading r;
  r.position = {2, 2};
  r.step = 5;
  r.drone[kE] = 1;
  MapReplica replica;
  replica.Reset(5, 5, 3, 1, 0);
  // THEN its cell and every cell it could enter are possible, not certain
  const MoveRisk risk = MoveRisks(r, replica, DroneMask::kPeerMoves);
  for (int k : {kN, kNE, kE, kSE, kS}) EXPECT_TRUE(Possible(risk[k])) << kMoveName[k];
  for (int k : {kSW, kW, kNW}) EXPECT_EQ(risk[k], 0) << kMoveName[k];
}

TEST(DroneMask, SafeMovesNeverCollideAndCertainOnesAlwaysDo) {
  // GIVEN random placements of 4 drones on a cluttered 6 x 6 plan
  const std::vector<std::string> rows = {"......", ".#....", "......", "...#..", "......", "......"};
  std::mt19937_64 rng(7);
  int safe_checked = 0, certain_checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Cell> starts;
    while (starts.size() < 4) {
      const Cell c{int(rng() % 6), int(rng() % 6)};
      if (rows[size_t(c.row)][size_t(c.col)] == '.' &&
          std::find(starts.begin(), starts.end(), c) == starts.end())
        starts.push_back(c);
    }
    const Scenario s = Plan(rows, starts);
    Swarm swarm(s, 4, DroneMask::kPeerMoves);
    const int j = 2;  // two lower ids move first, one higher id after
    const MoveRisk risk = swarm.Risk(j);
    const std::vector<int> moves0 = ShieldedMoves(swarm.Risk(0));
    const std::vector<int> moves1 = ShieldedMoves(swarm.Risk(1));
    // WHEN drone j takes each move while drones 0 and 1 make any move their
    // shields allow (whatever their policies prefer)
    for (int k = 0; k < kNumActions; ++k) {
      if (risk[k] != 0 && risk[k] != kCertainCrash) continue;
      bool always = true, never = true;
      for (int a0 : moves0) {
        for (int a1 : moves1) {
          World w(proto::EnvConfig{});
          w.Reset(s, 4, 0);
          w.Step(std::vector<int>{a0, a1, k, 0});
          const bool crashed = w.readings()[j].crashed;
          always = always && crashed;
          never = never && !crashed;
        }
      }
      // THEN a safe move crashes in no case, a certain one in every case
      if (risk[k] == 0) {
        EXPECT_TRUE(never) << "trial " << trial << " move " << kMoveName[k];
      } else {
        EXPECT_TRUE(always) << "trial " << trial << " move " << kMoveName[k];
      }
      (risk[k] == 0 ? safe_checked : certain_checked)++;
    }
  }
  EXPECT_GT(safe_checked, 300);
  EXPECT_GT(certain_checked, 60);
}

TEST(DroneMask, ShieldTakesTheLeastRiskyMoveAndKeepsThePickWhenAllAreCertain) {
  const float logits[8] = {0, 1, 5, 4, 3, 0, 0, 0};
  MoveRisk risk;
  risk.fill(kCertainCrash);
  // GIVEN every move certain THEN the pick stands (any move loses the drone)
  EXPECT_EQ(ShieldMove(logits, risk, kE), kE);
  // GIVEN two possible moves THEN the less likely crash wins over the higher logit
  risk[kSE] = 40;
  risk[kW] = 20;
  EXPECT_EQ(ShieldMove(logits, risk, kE), kW);
  // GIVEN equal chances THEN the higher logit wins; a safe pick always stands
  risk[kSE] = 20;
  EXPECT_EQ(ShieldMove(logits, risk, kE), kSE);
  risk[kN] = 0;
  EXPECT_EQ(ShieldMove(logits, risk, kN), kN);
  EXPECT_EQ(ShieldMove(logits, risk, kE), kN);
}

TEST(DroneMask, DroneStepsShieldsWithThePeersPositions) {
  // GIVEN drone 1 of two with drone 0 two cells north (unsensed), a policy that prefers N
  const Scenario s = Plan({".....", ".....", ".....", "....."}, {{0, 2}, {2, 2}});
  Swarm swarm(s, 2, DroneMask::kPeerMoves);
  nn::Network net({.obs_dim = 21, .lstm_hidden = 4, .head_hidden = 4});
  for (const nn::ParamSpec& p : net.Parameters())
    if (p.name == "actor.2.bias") net.params()[p.offset + kN] = 2, net.params()[p.offset + kS] = 1;
  for (const DroneMask mask : {DroneMask::kSensed, DroneMask::kPeerMoves}) {
    DroneSteps steps(proto::LearnerConfig{}, 1, 21, mask);
    steps.ResetState(net.config());
    steps.Start(0, swarm.views[1], swarm.world.readings()[1]);
    // WHEN it acts THEN only the peer-move mask turns away from N (drone 0 may enter it)
    steps.Act(net, nullptr, nullptr, -1);
    EXPECT_EQ(steps.actions()[0], mask == DroneMask::kPeerMoves ? kS : kN);
  }
}

}  // namespace
}  // namespace uavloc
