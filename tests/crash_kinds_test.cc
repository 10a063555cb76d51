// The crash kinds the World counts (common/report/crash_kinds.h, issue 14 item 2),
// each reproduced in the scenario that makes it: with the sensed-only mask
// (env.mask_drone_cells) it happens, with env.mask_peer_moves it does not; and
// the two rules that make more of a lower id's move certain (commit, seal).
#include <gtest/gtest.h>

#include "tests/drone_mask_harness.h"

namespace uavloc {
namespace {

using namespace testing;  // NOLINT: the harness of this test only

// The crash kinds of World::crash_kinds, each in the scenario that makes it,
// under the sensed-only mask (crashes) and the peer-move mask (none).
struct KindCase {
  const char* name;
  std::vector<std::string> rows;
  std::vector<Cell> starts;
  std::vector<std::vector<int>> prefs;  // per drone, best first
  int64_t CrashKinds::*kind;
};

TEST(CrashKinds, EachDroneCrashKindHappensSensedOnlyAndNotWithPeerMoves) {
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

TEST(CrashKinds, LowerIdCommitsWhenAHigherIdWouldHaveToGamble) {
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

TEST(CrashKinds, HigherIdDoesNotSealALowerIdInADeadEnd) {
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

TEST(CrashKinds, WorldCountsObstacleCrashesApart) {
  const Scenario s = Plan({"...", "...", "..."}, {{0, 0}, {1, 2}});
  World w(proto::EnvConfig{});
  w.Reset(s, 2, 0);
  w.Step(std::vector<int>{kN, kW});  // drone 0 off the map; drone 1 fine
  EXPECT_EQ(w.crash_kinds().obstacle, 1);
  EXPECT_EQ(w.crash_kinds().drone(), 0);
  EXPECT_EQ(w.crashes(), 1);
}

}  // namespace
}  // namespace uavloc
