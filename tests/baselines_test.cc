// The non-learned policies (agent/search/baselines.h): crash rule on flags, the signal
// belief, and each baseline on hand-made maps.
#include "agent/search/baselines.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/map/map_io.h"
#include "common/map/shortest_path.h"
#include "common/sensing/signal.h"
#include "trainer/evaluate.h"

namespace uavloc {
namespace {

Scenario MakeScenario(const std::string& name, const std::vector<std::string>& rows, Cell target,
                      std::vector<Cell> starts) {
  Scenario s;
  s.name = name;
  s.layout = name;
  s.grid = ParseLayoutRows(rows, name);
  s.target = target;
  s.starts = std::move(starts);
  return s;
}

// Open room with a wall in the middle: target behind the wall.
Scenario WallRoom() {
  return MakeScenario("wall",
                      {"....................", "....................", "....................",
                       "..........#.........", "..........#.........", "..........#.........",
                       "..........#.........", "..........#.........", "..........#.........",
                       "..........#.........", "....................", "...................."},
                      {6, 17}, {{6, 1}, {0, 0}});
}

// Rooms with doors and a dead end.
Scenario Rooms() {
  return MakeScenario(
      "rooms",
      {"#########################", "#.......#.......#.......#", "#.......#.......#.......#",
       "#.......#...............#", "#...............#.......#", "#.......#.......#.......#",
       "#####.#######.#####.#####", "#.......#.......#.......#", "#.......#...............#",
       "#.......#.......#.......#", "#...............#.......#", "#########################"},
      {9, 21}, {{2, 2}, {1, 1}});
}

Scenario Maze() {
  return MakeScenario("maze",
                      {"###############", "#.....#.......#", "#.###.#.#####.#", "#.#...#.#...#.#",
                       "#.#.###.#.#.#.#", "#.#.....#.#...#", "#.#######.#####", "#.........#...#",
                       "#########.#.#.#", "#...........#.#", "###############"},
                      {9, 13}, {{1, 1}, {1, 2}});
}

// GIVEN every pattern of 8 neighbour flags WHEN FlagsCrash is asked about each
// move THEN it agrees with Grid::MoveCrashes on the 3x3 grid with those obstacles.
TEST(Baselines, FlagsCrashMatchesGridRule) {
  for (int pattern = 0; pattern < 256; ++pattern) {
    Grid g(3, 3);
    SensorReading r;
    r.position = {1, 1};
    for (int a = 0; a < kNumActions; ++a) {
      r.obstacle[a] = (pattern >> a) & 1;
      g.SetObstacle(Moved({1, 1}, a), r.obstacle[a]);
    }
    for (int a = 0; a < kNumActions; ++a) {
      EXPECT_EQ(FlagsCrash(r, a), g.MoveCrashes({1, 1}, a))
          << "pattern " << pattern << " move " << a;
    }
  }
}

SensorReading ReadingAt(Cell p, const Grid& g, Cell target, const proto::EnvConfig& env) {
  SensorReading r;
  r.position = p;
  for (int a = 0; a < kNumActions; ++a) r.obstacle[a] = g.IsObstacle(Moved(p, a));
  r.signal = SignalStrength(Distance(p, target), env.signal());
  r.map_rows = g.rows();
  r.map_cols = g.cols();
  return r;
}

// GIVEN an open 21x21 map WHEN the belief takes a zero reading at the centre
// THEN exactly the cells at distance >= 6 remain candidates.
TEST(SignalBelief, ZeroReadingRulesOutTheWeakDisc) {
  proto::EnvConfig env;
  Grid g(21, 21);
  SignalBelief b;
  b.Reset(21, 21, 10, env);
  EXPECT_EQ(b.Candidates(), 21 * 21);
  b.Add(ReadingAt({10, 10}, g, {0, 0}, env));  // target far away: s = 0
  int expected = 0;
  for (int i = 0; i < g.size(); ++i) {
    const bool far = Distance(g.CellAt(i), {10, 10}) >= 6.0;
    expected += far;
    EXPECT_EQ(b.IsCandidate(i), far) << "cell " << i;
  }
  EXPECT_EQ(b.Candidates(), expected);
}

// GIVEN a target within the weak radius WHEN readings arrive from two cells
// THEN the candidates are exactly the cells at the measured distances, the
// set shrinks, and the true target stays a candidate.
TEST(SignalBelief, PositiveReadingsPinTheDistance) {
  proto::EnvConfig env;
  Grid g(21, 21);
  const Cell target{12, 14};
  SignalBelief b;
  b.Reset(21, 21, 10, env);
  const Cell p1{10, 10}, p2{13, 10};
  b.Add(ReadingAt(p1, g, target, env));
  const double d1 = Distance(p1, target);
  int ring = 0;
  for (int i = 0; i < g.size(); ++i) {
    const bool on = std::abs(Distance(g.CellAt(i), p1) - d1) < 1e-3;
    ring += on;
    EXPECT_EQ(b.IsCandidate(i), on) << "cell " << i;
  }
  EXPECT_EQ(b.Candidates(), ring);
  b.Add(ReadingAt(p2, g, target, env));
  EXPECT_LT(b.Candidates(), ring);
  EXPECT_GE(b.Candidates(), 1);
  EXPECT_TRUE(b.IsCandidate(target));
}

// GIVEN contradictory noisy readings WHEN they are added THEN the belief is
// never empty (it keeps the cells consistent with the most readings).
TEST(SignalBelief, ContradictionsNeverEmptyTheBelief) {
  proto::EnvConfig env;
  env.mutable_signal()->set_noise_std(0.02f);
  Grid g(15, 15);
  SignalBelief b;
  b.Reset(15, 15, 20, env);
  SensorReading r = ReadingAt({7, 7}, g, {7, 9}, env);  // s = 2/3 near the centre
  b.Add(r);
  r.position = {0, 0};
  r.signal = 0.9f;  // contradicts the first reading everywhere
  b.Add(r);
  EXPECT_GT(b.Candidates(), 0);
}

// GIVEN drone 1 in a dead end whose only exit drone 0 plans to enter WHEN
// drone 1 is found boxed in THEN drone 0 gives way and drone 1 can move; a
// drone trapped by a higher id (the World's order) cannot be freed.
TEST(Baselines, LowerIdDroneGivesWayToABoxedDrone) {
  const Grid g = ParseLayoutRows({"######", "#....#", "####.#", "######"}, "pocket");
  proto::EnvConfig env;
  std::vector<SensorReading> r = {ReadingAt({1, 3}, g, {0, 0}, env),
                                  ReadingAt({1, 1}, g, {0, 0}, env)};
  std::vector<DroneContext> ctx(2);
  for (int d = 0; d < 2; ++d) ctx[d].reading = &r[d];
  constexpr int kW = 6, kE = 2;
  std::vector<int> actions = {kW, 0};  // drone 0 into (1, 2), drone 1's only exit
  EXPECT_FALSE(MoveSafe(ctx, actions, 1, kE));
  ASSERT_TRUE(FreeBoxedDrone(ctx, actions, 1));
  EXPECT_NE(actions[0], kW);
  EXPECT_TRUE(MoveSafe(ctx, actions, 0, actions[0]));
  EXPECT_TRUE(MoveSafe(ctx, actions, 1, kE));
  // Drone 0 in the dead end, drone 1 on its exit, which drone 0 would have to
  // enter before drone 1 moves.
  r[0] = ReadingAt({1, 1}, g, {0, 0}, env);
  r[1] = ReadingAt({1, 2}, g, {0, 0}, env);
  actions = {kE, kW};
  EXPECT_FALSE(MoveSafe(ctx, actions, 0, kE));
  EXPECT_FALSE(FreeBoxedDrone(ctx, actions, 0));
}

proto::EnvConfig SmallEnv() {
  proto::EnvConfig env;
  env.set_max_steps(600);
  return env;
}

struct Case {
  const char* policy;
  int drones;
  bool must_succeed;
};

// GIVEN hand-made maps WHEN each baseline runs with 1 and 2 drones THEN no
// drone crashes, and the searchers (belief, frontier, oracle) localize the target.
TEST(Baselines, NeverCrashAndSearchersSucceed) {
  const std::vector<Scenario> maps = {WallRoom(), Rooms(), Maze()};
  const Case cases[] = {{"random", 1, false},  {"random", 2, false}, {"frontier", 1, true},
                        {"frontier", 2, true}, {"belief", 1, true},  {"belief", 2, true},
                        {"oracle", 1, true},   {"oracle", 2, true}};
  for (const Case& c : cases) {
    auto policy = MakeBaselinePolicy(c.policy, SmallEnv(), 7);
    ASSERT_NE(policy, nullptr) << c.policy;
    const EvalReport rep = Evaluate(*policy, maps, c.drones, SmallEnv());
    for (const EpisodeResult& e : rep.episodes) {
      EXPECT_EQ(e.crashes, 0) << c.policy << " x" << c.drones << " on " << e.scenario;
      if (c.must_succeed) {
        EXPECT_TRUE(e.success) << c.policy << " x" << c.drones << " on " << e.scenario;
      }
    }
  }
  EXPECT_EQ(MakeBaselinePolicy("nope", SmallEnv(), 1), nullptr);
}

// GIVEN the oracle WHEN it runs alone THEN its step count equals OracleSteps
// (and with two drones it is no worse than the nearest start's shortest path).
TEST(Baselines, OracleStepsEqualShortestPath) {
  const std::vector<Scenario> maps = {WallRoom(), Rooms(), Maze()};
  for (int drones : {1, 2}) {
    auto policy = MakeBaselinePolicy("oracle", SmallEnv(), 1);
    const EvalReport rep = Evaluate(*policy, maps, drones, SmallEnv());
    for (size_t i = 0; i < maps.size(); ++i) {
      const EpisodeResult& e = rep.episodes[i];
      ASSERT_TRUE(e.success) << e.scenario;
      EXPECT_EQ(e.oracle, OracleSteps(maps[i], drones, SmallEnv().detection()));
      EXPECT_EQ(e.steps, e.oracle) << e.scenario << " drones " << drones;
    }
  }
}

// GIVEN quantised or noisy signals WHEN the belief searcher runs THEN it still
// localizes the target on every hand-made map.
TEST(Baselines, BeliefCopesWithQuantisedAndNoisySignals) {
  const std::vector<Scenario> maps = {WallRoom(), Rooms(), Maze()};
  for (int mode = 0; mode < 2; ++mode) {
    proto::EnvConfig env = SmallEnv();
    if (mode == 0) env.mutable_signal()->set_quantize(true);
    if (mode == 1) env.mutable_signal()->set_noise_std(0.05f);
    auto policy = MakeBaselinePolicy("belief", env, 3);
    const EvalReport rep = Evaluate(*policy, maps, 1, env);
    for (const EpisodeResult& e : rep.episodes) {
      EXPECT_TRUE(e.success) << "mode " << mode << " on " << e.scenario;
      EXPECT_EQ(e.crashes, 0) << "mode " << mode << " on " << e.scenario;
    }
  }
}

}  // namespace
}  // namespace uavloc
