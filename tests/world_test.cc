// The ground-truth simulator (world/world.h, DESIGN §2) on hand-made maps.
#include "world/world.h"

#include <gtest/gtest.h>

#include "common/map/map_io.h"
#include "common/sensing/signal.h"

namespace uavloc {
namespace {

// A scenario from rows of '.' free / '#' obstacle (no border unless drawn).
Scenario Make(std::vector<std::string> rows, Cell target, std::vector<Cell> starts) {
  Scenario s;
  s.name = "hand";
  s.layout = "hand";
  s.grid = ParseLayoutRows(rows, "hand");
  s.target = target;
  s.starts = std::move(starts);
  return s;
}
const std::vector<std::string> kOpen9 = {".........", ".........", ".........",
                                         ".........", ".........", ".........",
                                         ".........", ".........", "........."};

TEST(World, EachActionMovesOneCellInActionOrder) {
  const Scenario s = Make(kOpen9, {8, 8}, {{4, 4}});
  World w(proto::EnvConfig{});
  const Cell expect[] = {{3, 4}, {3, 5}, {4, 5}, {5, 5}, {5, 4}, {5, 3}, {4, 3}, {3, 3}};
  for (int a = 0; a < kNumActions; ++a) {
    // GIVEN a drone in the centre WHEN it takes action a THEN it moves N, NE, E, ... NW
    w.Reset(s, 1, 0);
    const int act[] = {a};
    w.Step(act);
    EXPECT_EQ(w.readings()[0].position, expect[a]) << kMoveName[a];
    EXPECT_TRUE(w.readings()[0].active) << kMoveName[a];
    EXPECT_FALSE(w.readings()[0].crashed) << kMoveName[a];
    EXPECT_EQ(w.readings()[0].step, 1);
  }
}

TEST(World, CrashesIntoObstacleBorderSqueezeAndInvalidAction) {
  // Row 1: obstacle E of (1,1); (0,0) is the corner; (2,1)->(3,2) squeezes
  // between (2,2) and (3,1); (2,3)->(3,2) has only (2,2) blocked.
  const Scenario s = Make({"......", "..#...", "..#.#.", ".#..#.", "......"}, {4, 5},
                          {{1, 1}, {0, 0}, {2, 1}, {2, 3}, {2, 5}});
  struct Case {
    int start, action;
    bool crash;
    const char* why;
  };
  const Case cases[] = {
      {0, 2, true, "into an obstacle"}, {1, 0, true, "off the top"},
      {1, 6, true, "off the left"},     {1, 7, true, "off a corner"},
      {2, 3, true, "diagonal squeeze"}, {3, 5, false, "diagonal with one side blocked"},
      {4, 2, true, "off the right"},    {0, -1, true, "action -1"},
      {0, 8, true, "action 8"},         {0, 4, false, "a free move"},
  };
  for (const Case& c : cases) {
    Scenario one = s;
    one.starts = {s.starts[size_t(c.start)]};
    World w(proto::EnvConfig{});
    w.Reset(one, 1, 0);
    const int act[] = {c.action};
    w.Step(act);
    const SensorReading& r = w.readings()[0];
    EXPECT_EQ(r.crashed, c.crash) << c.why;
    EXPECT_EQ(r.active, !c.crash) << c.why;
    EXPECT_EQ(w.crashes(), c.crash ? 1 : 0) << c.why;
    // A crashed drone stays where it was; a lone crashed drone ends the episode.
    if (c.crash) {
      EXPECT_EQ(r.position, one.starts[0]) << c.why;
    }
    EXPECT_EQ(r.done, c.crash) << c.why;
    EXPECT_FALSE(r.success) << c.why;
  }
}

TEST(World, DroneCollisionsResolvedInAscendingId) {
  struct Case {
    std::vector<Cell> starts;
    std::vector<int> actions;
    std::vector<bool> crashed;
    const char* why;
  };
  const Case cases[] = {
      {{{4, 4}, {4, 5}}, {2, 2}, {true, false}, "0 moves into 1's cell before 1 moves"},
      {{{4, 4}, {4, 5}}, {6, 6}, {false, false}, "1 follows 0 into the cell 0 left"},
      {{{4, 3}, {4, 5}}, {2, 6}, {false, true}, "both into one cell: the higher id crashes"},
      {{{4, 4}, {3, 4}, {2, 4}},
       {0, 0, 0},
       {true, true, false},
       "a queue: 0 and 1 hit waiting drones"},
      {{{4, 4}, {4, 5}}, {2, 6}, {true, false}, "swap: 0 crashes, 1 may enter its cell"},
  };
  for (const Case& c : cases) {
    const Scenario s = Make(kOpen9, {8, 0}, c.starts);
    World w(proto::EnvConfig{});
    w.Reset(s, int(c.starts.size()), 0);
    w.Step(c.actions);
    for (size_t d = 0; d < c.starts.size(); ++d) {
      EXPECT_EQ(w.readings()[d].crashed, c.crashed[d]) << c.why << " drone " << d;
    }
    EXPECT_FALSE(w.done()) << c.why;
  }
  // A crashed drone is no obstacle: another may fly into its cell.
  const Scenario s = Make(kOpen9, {8, 0}, {{0, 4}, {1, 4}});
  World w(proto::EnvConfig{});
  w.Reset(s, 2, 0);
  w.Step(std::vector<int>{0, 6});  // 0 flies off the map; 1 moves W
  ASSERT_TRUE(w.readings()[0].crashed);
  w.Step(std::vector<int>{0, 1});  // 1 moves NE onto (0, 4), where 0 crashed
  EXPECT_FALSE(w.readings()[1].crashed);
  EXPECT_EQ(w.readings()[1].position, (Cell{0, 4}));
  EXPECT_FALSE(w.readings()[0].crashed);  // crashed only in the step it happened
  EXPECT_FALSE(w.readings()[0].active);
}

TEST(World, ObstacleFlagsInActionOrder) {
  const Scenario s = Make({"#..", "...", "..#"}, {1, 2}, {{0, 1}, {1, 1}});
  World w(proto::EnvConfig{});
  w.Reset(s, 2, 0);
  using Flags = std::array<uint8_t, kNumActions>;
  // (0,1): N, NE, NW off map; W is the obstacle (0,0).
  EXPECT_EQ(w.readings()[0].obstacle, (Flags{1, 1, 0, 0, 0, 0, 1, 1}));
  // (1,1): NW (0,0) and SE (2,2); the drone at (0,1) is not an obstacle.
  EXPECT_EQ(w.readings()[1].obstacle, (Flags{0, 0, 0, 1, 0, 0, 0, 1}));
}

TEST(World, SignalContinuousQuantizedAndNoisy) {
  const Scenario s = Make(kOpen9, {4, 8}, {{4, 2}, {4, 4}, {0, 0}});
  proto::EnvConfig env;
  World w(env);
  w.Reset(s, 3, 0);
  EXPECT_FLOAT_EQ(w.readings()[0].signal, 0.f);      // d = 6
  EXPECT_FLOAT_EQ(w.readings()[1].signal, 1.f / 3);  // d = 4
  EXPECT_FLOAT_EQ(w.readings()[2].signal, 0.f);      // d = 8.9
  env.mutable_signal()->set_quantize(true);
  World q(env);
  q.Reset(s, 3, 0);
  EXPECT_FLOAT_EQ(q.readings()[0].signal, 1.f / 3);  // weak section: d <= 6
  EXPECT_FLOAT_EQ(q.readings()[1].signal, 1.f / 3);
  EXPECT_FLOAT_EQ(q.readings()[2].signal, 0.f);
  // Noise: clamped to [0, 1], reproducible from the seed, not the clean value.
  // (Drones oscillate W/E, never within 3 cells of the target.)
  const Scenario far = Make(kOpen9, {4, 8}, {{4, 2}, {4, 4}, {0, 1}});
  env.mutable_signal()->set_quantize(false);
  env.mutable_signal()->set_noise_std(0.3f);
  std::mt19937_64 r1(5), r2(5);
  World n1(env), n2(env);
  n1.SetRng(&r1);
  n2.SetRng(&r2);
  n1.Reset(far, 3, 0);
  n2.Reset(far, 3, 0);
  int differs = 0;
  for (int t = 0; t < 20; ++t) {
    const int a = t % 2 ? 2 : 6;
    const std::vector<int> act = {a, a, a};
    n1.Step(act);
    n2.Step(act);
    for (int d = 0; d < 3; ++d) {
      const float v = n1.readings()[size_t(d)].signal;
      EXPECT_GE(v, 0.f);
      EXPECT_LE(v, 1.f);
      EXPECT_EQ(v, n2.readings()[size_t(d)].signal);
      differs += v != SignalStrength(Distance(n1.positions()[size_t(d)], far.target), env.signal());
    }
  }
  EXPECT_FALSE(n1.done());
  EXPECT_GT(differs, 20);
}

TEST(World, SuccessWhenAnyActiveDroneLocalizes) {
  // GIVEN a wall between drone 0 and the target, drone 1 further away in the open
  const Scenario s = Make({".........", ".........", "###.#####", ".........", "........."}, {4, 1},
                          {{0, 1}, {0, 6}});
  World w(proto::EnvConfig{});
  w.Reset(s, 2, 3);
  w.Step(std::vector<int>{4, 4});  // 0 to (1,1): d = 3 but the wall blocks sight
  EXPECT_FALSE(w.done());
  EXPECT_FALSE(w.readings()[0].localized);
  w.Step(std::vector<int>{4, 5});  // both fly into the wall: no drone left, no success
  EXPECT_TRUE(w.readings()[0].crashed);
  EXPECT_TRUE(w.readings()[1].crashed);
  EXPECT_TRUE(w.done());
  EXPECT_FALSE(w.success());

  World v(proto::EnvConfig{});
  const Scenario t = Make({".........", ".........", "###.#####", ".........", "........."}, {4, 3},
                          {{0, 1}, {0, 6}});
  v.Reset(t, 2, 3);
  v.Step(std::vector<int>{3, 4});  // 0 to (1,2): d = 3.16, no; 1 to (1,6)
  EXPECT_FALSE(v.done());
  v.Step(std::vector<int>{3, 6});  // 0 to (2,3), the doorway: d = 2 with sight
  ASSERT_TRUE(v.done());
  EXPECT_TRUE(v.success());
  for (const SensorReading& r : v.readings()) {
    EXPECT_TRUE(r.success && r.done && !r.truncated);
    EXPECT_EQ(r.episode, 3);
    EXPECT_EQ(r.step, 2);
    EXPECT_EQ(r.map_rows, 5);
    EXPECT_EQ(r.map_cols, 9);
  }
  EXPECT_TRUE(v.readings()[0].localized);
  EXPECT_FALSE(v.readings()[1].localized);
  // Stepping a finished episode changes nothing.
  v.Step(std::vector<int>{0, 0});
  EXPECT_EQ(v.step(), 2);
  EXPECT_EQ(v.readings()[0].position, (Cell{2, 3}));
}

TEST(World, TruncatedAtMaxSteps) {
  proto::EnvConfig env;
  env.set_max_steps(3);
  const Scenario s = Make(kOpen9, {8, 8}, {{0, 0}});
  World w(env);
  w.Reset(s, 1, 0);
  for (int t = 1; t <= 3; ++t) {
    w.Step(std::vector<int>{t % 2 ? 2 : 6});
    EXPECT_EQ(w.readings()[0].truncated, t == 3) << t;
    EXPECT_EQ(w.readings()[0].done, t == 3) << t;
    EXPECT_FALSE(w.readings()[0].success);
    EXPECT_TRUE(w.readings()[0].active);
  }
}

TEST(World, NeighbourQuadrantsOfActiveDronesWithinFourCells) {
  struct Case {
    int dy, dx;
    int quadrant;  // -1 = none
  };
  const Case cases[] = {{-1, 0, 0}, {-2, 3, 0},   {0, -1, 1}, {-1, -1, 1}, {1, 0, 2},
                        {3, -2, 2}, {0, 1, 3},    {2, 2, 3},  {0, 4, 3},   {-4, 0, 0},
                        {3, 3, -1}, {-3, -3, -1}, {4, 1, -1}};
  for (const Case& c : cases) {
    const Scenario s = Make(kOpen9, {8, 8}, {{4, 4}, {4 + c.dy, 4 + c.dx}});
    World w(proto::EnvConfig{});
    w.Reset(s, 2, 0);
    for (int q = 0; q < kNumQuadrants; ++q) {
      EXPECT_EQ(w.readings()[0].neighbour[size_t(q)], q == c.quadrant)
          << "dy " << c.dy << " dx " << c.dx << " quadrant " << q;
    }
  }
  // A crashed drone is not a neighbour.
  const Scenario s = Make(kOpen9, {8, 8}, {{4, 4}, {0, 4}});
  World w(proto::EnvConfig{});
  w.Reset(s, 2, 0);
  ASSERT_EQ(w.readings()[0].neighbour[0], 1);
  w.Step(std::vector<int>{4, 0});  // 1 flies off the map
  EXPECT_EQ(w.readings()[0].neighbour, (std::array<uint8_t, kNumQuadrants>{}));
}

TEST(World, ResetRejectsTooFewOrBadStarts) {
  World w(proto::EnvConfig{});
  EXPECT_THROW(w.Reset(Make(kOpen9, {8, 8}, {{0, 0}}), 2, 0), std::invalid_argument);
  EXPECT_THROW(w.Reset(Make(kOpen9, {8, 8}, {{0, 0}, {0, 0}}), 2, 0), std::invalid_argument);
  EXPECT_THROW(w.Reset(Make(kOpen9, {8, 8}, {{0, 9}}), 1, 0), std::invalid_argument);
}

}  // namespace
}  // namespace uavloc
