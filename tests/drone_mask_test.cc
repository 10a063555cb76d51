// env.mask_peer_moves (issue 14, item 2): what a drone can know for certain
// about its peers' moves. The position register of MapReplica carries each
// peer's cell after a step; MoveRisks turns it and the obstacle sensor into
// certain / possible / safe moves; ShieldMove picks the least risky one. The
// crash kinds the World counts are reproduced one by one, with the sensed-only
// mask (env.mask_drone_cells) crashing and the peer-move mask not.
#include <gtest/gtest.h>

#include <random>

#include "agent/delta_exchange.h"
#include "agent/drone_mask.h"
#include "agent/drone_steps.h"
#include "agent/drone_view.h"
#include "common/map_io.h"
#include "world/world.h"

namespace uavloc {
namespace {

constexpr int kN = 0, kNE = 1, kE = 2, kSE = 3, kS = 4, kSW = 5, kW = 6, kNW = 7;

bool Possible(uint8_t risk) { return risk > 0 && risk < kCertainCrash; }

Scenario Plan(std::vector<std::string> rows, std::vector<Cell> starts) {
  Scenario s;
  s.name = s.layout = "plan";
  s.grid = ParseLayoutRows(rows, "plan");
  s.target = {0, 0};
  s.starts = std::move(starts);
  return s;
}

// One env run the way both runtimes run it (DroneView order: OnStep, the
// peers' deltas, then the decision), each drone moving by its own logits
// through the shield of `mask`.
struct Swarm {
  Swarm(Scenario s, int n, DroneMask mask)
      : scenario(std::move(s)), world(proto::EnvConfig{}), exchange(proto::EnvConfig{}, n), mask(mask) {
    world.Reset(scenario, n, 0);
    views.assign(size_t(n), DroneView(proto::EnvConfig{}, InputGroups{.neighbour = true}));
    for (int d = 0; d < n; ++d) views[size_t(d)].OnReset(world.readings()[size_t(d)], n, d);
    exchange.Exchange(0, views, rng);
  }
  MoveRisk Risk(int d) const {
    return MoveRisks(world.readings()[size_t(d)], views[size_t(d)].replica(), mask);
  }
  // Each drone's policy prefers moves in the order of `prefs[d]`.
  void Step(const std::vector<std::vector<int>>& prefs) {
    std::vector<int> actions;
    for (size_t d = 0; d < prefs.size(); ++d) {
      float logits[kNumActions] = {};
      for (size_t i = 0; i < prefs[d].size(); ++i) logits[prefs[d][i]] = float(10 - i);
      actions.push_back(ShieldMove(logits, Risk(int(d)), prefs[d][0]));
    }
    world.Step(actions);
    for (size_t d = 0; d < views.size(); ++d) views[d].OnStep(world.readings()[d]);
    exchange.Exchange(world.step(), views, rng);
  }
  Scenario scenario;  // the World keeps a pointer to it
  World world;
  std::vector<DroneView> views;
  DeltaExchange exchange;
  std::mt19937_64 rng{1};
  DroneMask mask;
};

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

// The moves a drone with these risks can make, whatever its policy prefers:
// ShieldMove of every first and second choice.
std::vector<int> ShieldedMoves(const MoveRisk& risk) {
  std::vector<int> moves;
  for (int a = 0; a < kNumActions; ++a) {
    for (int b = 0; b < kNumActions; ++b) {
      float logits[kNumActions] = {};
      logits[b] = 1;
      logits[a] = 2;
      const int m = ShieldMove(logits, risk, a);
      if (std::find(moves.begin(), moves.end(), m) == moves.end()) moves.push_back(m);
    }
  }
  return moves;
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

// The crash kinds of World::crash_kinds, each in the scenario that makes it,
// under the sensed-only mask (crashes) and the peer-move mask (none).
struct KindCase {
  const char* name;
  std::vector<std::string> rows;
  std::vector<Cell> starts;
  std::vector<std::vector<int>> prefs;  // per drone, best first
  int64_t CrashKinds::*kind;
};

TEST(DroneMask, EachDroneCrashKindHappensSensedOnlyAndNotWithPeerMoves) {
  const KindCase cases[] = {
      // Drone 0 moves E into the gap; drone 1, two cells east, moves W into
      // it: the sensor never saw drone 0.
      {"entered, unseen", {".....", ".....", "....."}, {{1, 1}, {1, 3}}, {{kE}, {kW, kS}},
       &CrashKinds::entered_unseen},
      // Drone 1 sees drone 0 diagonally (NW) but not where it is going (N of drone 1).
      {"entered, seen", {".....", ".....", ".....", "....."}, {{1, 1}, {2, 2}}, {{kE}, {kN, kS}},
       &CrashKinds::entered},
      // Drone 1 in a dead end: its only exits hold drone 0 (lower, moves away
      // first) and drone 2 (higher, still there). Sensed-only both are
      // certain and the pick (drone 2's cell) stands; with peer moves drone 0's
      // cell is only possible and is taken.
      {"held", {"#####", "#...#", "#.#.#", "#####"}, {{1, 2}, {1, 1}, {2, 1}}, {{kE}, {kS, kE}, {kN}},
       &CrashKinds::held},
  };
  for (const KindCase& c : cases) {
    for (const DroneMask mask : {DroneMask::kSensed, DroneMask::kPeerMoves}) {
      Swarm swarm(Plan(c.rows, c.starts), int(c.starts.size()), mask);
      swarm.Step(c.prefs);
      const CrashKinds& k = swarm.world.crash_kinds();
      if (mask == DroneMask::kSensed) {
        EXPECT_EQ(k.*c.kind, 1) << c.name;
      } else {
        EXPECT_EQ(k.total(), 0) << c.name;
      }
    }
  }
}

TEST(DroneMask, LowerIdCommitsWhenAHigherIdWouldHaveToGamble) {
  // GIVEN drone 1 in a pocket whose three exits drone 0, free in the open,
  // could all enter first
  const Scenario s = Plan({"......", "....##", ".....#", "....##", "......"}, {{2, 2}, {2, 4}});
  Swarm swarm(s, 2, DroneMask::kPeerMoves);
  // WHEN both work out their risks
  const MoveRisk r0 = swarm.Risk(0), r1 = swarm.Risk(1);
  // THEN drone 0 singles out one safe move, whatever its policy prefers ...
  const std::vector<int> moves0 = ShieldedMoves(r0);
  ASSERT_EQ(moves0.size(), 1u);
  EXPECT_EQ(r0[size_t(moves0[0])], 0);
  // ... and drone 1 knows it: its three exits are safe
  for (int k : {kSW, kW, kNW}) EXPECT_EQ(r1[k], 0) << kMoveName[k];
  // AND no pair of moves the shields allow crashes
  for (int a1 : ShieldedMoves(r1)) {
    World w(proto::EnvConfig{});
    w.Reset(s, 2, 0);
    w.Step(std::vector<int>{moves0[0], a1});
    EXPECT_EQ(w.crashes(), 0) << kMoveName[a1];
  }
}

TEST(DroneMask, HigherIdDoesNotSealALowerIdInADeadEnd) {
  // GIVEN drone 0 in a one-wide corridor whose end (row 0) is a dead end, and
  // drone 1 right behind it, both preferring north
  const Scenario s = Plan({"#.###", "#.###", "#.###", "#...#", "#####"}, {{1, 1}, {2, 1}});
  Swarm swarm(s, 2, DroneMask::kPeerMoves);
  // THEN following drone 0 into its cell is scored (drone 0 could only come
  // back into drone 1 next step), though not a crash of drone 1's own
  const MoveRisk r1 = swarm.Risk(1);
  EXPECT_TRUE(Possible(r1[kN]));
  EXPECT_EQ(r1[kS], 0);
  // WHEN both fly north-first for two steps THEN drone 1 backs off and nobody crashes
  swarm.Step({{kN}, {kN, kS}});
  EXPECT_EQ(swarm.world.positions()[1], (Cell{3, 1}));
  swarm.Step({{kS}, {kN, kE}});
  EXPECT_EQ(swarm.world.crashes(), 0);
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

TEST(DroneMask, WorldCountsObstacleCrashesApart) {
  const Scenario s = Plan({"...", "...", "..."}, {{0, 0}, {1, 2}});
  World w(proto::EnvConfig{});
  w.Reset(s, 2, 0);
  w.Step(std::vector<int>{kN, kW});  // drone 0 off the map; drone 1 fine
  EXPECT_EQ(w.crash_kinds().obstacle, 1);
  EXPECT_EQ(w.crash_kinds().drone(), 0);
  EXPECT_EQ(w.crashes(), 1);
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
