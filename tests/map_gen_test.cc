// The floor-plan generator and placements (world/map_gen.h): deterministic,
// connected, building-like, seed streams disjoint from the test suites.
#include "world/map_gen.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "common/proto/config.pb.h"
#include "common/sensing/signal.h"
#include "world/suites.h"

namespace uavloc {
namespace {

double InteriorDensity(const Grid& g) {
  int obstacles = 0;
  for (int r = 1; r + 1 < g.rows(); ++r) {
    for (int c = 1; c + 1 < g.cols(); ++c) obstacles += g.IsObstacle({r, c});
  }
  return double(obstacles) / double((g.rows() - 2) * (g.cols() - 2));
}

TEST(MapGen, SameSeedGivesSameGrid) {
  struct Case {
    int rows, cols;
    uint64_t seed;
  };
  for (const Case& c : {Case{20, 30, 1}, Case{40, 40, 99}, Case{64, 64, 7}, Case{96, 80, 12345}}) {
    // GIVEN a size and seed WHEN generating twice THEN the grids are identical
    const Grid a = GenerateFloorPlan(c.rows, c.cols, c.seed);
    const Grid b = GenerateFloorPlan(c.rows, c.cols, c.seed);
    EXPECT_EQ(a.raw(), b.raw()) << c.rows << "x" << c.cols << " seed " << c.seed;
    // AND another seed gives another plan
    EXPECT_NE(a.raw(), GenerateFloorPlan(c.rows, c.cols, c.seed + 1).raw());
  }
}

TEST(MapGen, TrainPlansAreConnectedWalledAndLikeTheAuthorsMaps) {
  // GIVEN the first 40 train layouts of the default env (20..64 x 30..64)
  const proto::EnvConfig env;
  BfsScratch scratch;
  double density_sum = 0;
  for (int i = 0; i < 40; ++i) {
    const LayoutSpec spec = TrainLayoutSpec(env, 1, i);
    ASSERT_GE(spec.rows, env.train_min_rows());
    ASSERT_LE(spec.rows, env.train_max_rows());
    ASSERT_GE(spec.cols, env.train_min_cols());
    ASSERT_LE(spec.cols, env.train_max_cols());
    const Grid g = GenerateFloorPlan(spec.rows, spec.cols, spec.seed);
    // THEN each has the requested size, an outer wall and one connected free region
    ASSERT_EQ(g.rows(), spec.rows);
    ASSERT_EQ(g.cols(), spec.cols);
    for (int r = 0; r < g.rows(); ++r) {
      EXPECT_TRUE(g.IsObstacle({r, 0}) && g.IsObstacle({r, g.cols() - 1})) << i;
    }
    for (int c = 0; c < g.cols(); ++c) {
      EXPECT_TRUE(g.IsObstacle({0, c}) && g.IsObstacle({g.rows() - 1, c})) << i;
    }
    EXPECT_TRUE(IsConnected(g, &scratch)) << "layout " << i;
    // AND it is mostly open with walls (authors' maps: 12-19 % of the interior)
    const double density = InteriorDensity(g);
    EXPECT_GT(density, 0.08) << i;
    EXPECT_LT(density, 0.28) << i;
    density_sum += density;
  }
  EXPECT_NEAR(density_sum / 40, 0.17, 0.04);
}

TEST(MapGen, PlansHaveRoomsNotOneHall) {
  // GIVEN a 64x64 plan WHEN looking at interior rows THEN several contain a wall
  // run of at least min_room cells (room walls), unlike an open hall
  const Grid g = GenerateFloorPlan(64, 64, 3);
  int walled_rows = 0;
  for (int r = 1; r + 1 < g.rows(); ++r) {
    int run = 0, best = 0;
    for (int c = 1; c + 1 < g.cols(); ++c) {
      run = g.IsObstacle({r, c}) ? run + 1 : 0;
      best = std::max(best, run);
    }
    walled_rows += best >= 4;
  }
  EXPECT_GE(walled_rows, 4);
}

// GIVEN 300 train buildings of the test suites' sizes WHEN their interior
// walls are counted THEN a wall goes on past two collinear wall cells at the
// rate the rollout's "lines" prior assumes (env.rollout.line_continue), far
// above the rate of walls in general and behind two free cells.
TEST(MapGen, WallLinesGoOnAtTheRolloutPriorsRate) {
  int64_t cells = 0, walls = 0, after_walls = 0, go_on = 0, after_free = 0, free_wall = 0;
  for (int k = 0; k < 300; ++k) {
    const int rows = 22 + k % 19, cols = 32 + (k * 7) % 9;
    const Grid g = GenerateFloorPlan(rows, cols, 1000 + k);
    for (int r = 1; r < rows - 1; ++r) {
      for (int c = 1; c < cols - 1; ++c) {
        const bool wall = g.IsObstacle({r, c});
        ++cells, walls += wall;
        for (int a = 0; a < kNumActions; a += 2) {  // from N, E, S, W
          const Cell one = Moved({r, c}, a), two = Moved(one, a);
          if (two.row < 1 || two.col < 1 || two.row >= rows - 1 || two.col >= cols - 1) continue;
          if (g.IsObstacle(one) && g.IsObstacle(two)) ++after_walls, go_on += wall;
          if (g.IsFree(one) && g.IsFree(two)) ++after_free, free_wall += wall;
        }
      }
    }
  }
  const double p_wall = double(walls) / cells, p_go_on = double(go_on) / after_walls;
  const double p_after_free = double(free_wall) / after_free;
  std::printf("interior walls %.3f, after two collinear walls %.3f, after two free cells %.3f\n",
              p_wall, p_go_on, p_after_free);
  EXPECT_NEAR(p_go_on, proto::RolloutConfig().line_continue(), 0.01);
  EXPECT_GT(p_go_on, 3 * p_wall);
  EXPECT_LT(p_after_free, p_wall);
}

TEST(MapGen, RejectsSizesOutOfRange) {
  for (auto [rows, cols] :
       {std::pair{7, 30}, std::pair{30, 7}, std::pair{2000, 30}, std::pair{0, 0}}) {
    EXPECT_THROW(GenerateFloorPlan(rows, cols, 1), std::invalid_argument) << rows << "x" << cols;
  }
  EXPECT_NO_THROW(GenerateFloorPlan(8, 8, 1));  // the smallest train size the config allows
}

TEST(MapGen, UniformIntCoversItsRangeOnly) {
  std::mt19937_64 rng(5);
  std::set<int> seen;
  for (int i = 0; i < 2000; ++i) {
    const int v = UniformInt(rng, -3, 4);
    ASSERT_GE(v, -3);
    ASSERT_LE(v, 4);
    seen.insert(v);
  }
  EXPECT_EQ(seen.size(), 8u);
  EXPECT_EQ(UniformInt(rng, 9, 9), 9);
  const double u = Uniform01(rng);
  EXPECT_TRUE(u >= 0 && u < 1);
}

TEST(MapGen, TrainLayoutsNeverEqualTestLayouts) {
  // GIVEN the 20 test-suite layouts
  std::set<uint64_t> test_seeds;
  std::vector<std::pair<LayoutSpec, Grid>> tests;
  for (const SuiteSpec* s : GeneratedSuiteSpecs()) {
    for (int i = 0; i < s->layouts; ++i) {
      const LayoutSpec ls = MakeLayoutSpec(s->stream, s->base_seed, i, s->min_rows, s->max_rows,
                                           s->min_cols, s->max_cols);
      test_seeds.insert(ls.seed);
      tests.push_back({ls, GenerateFloorPlan(ls.rows, ls.cols, ls.seed)});
    }
  }
  // WHEN drawing the first 10 000 train layouts of a few train seeds
  const proto::EnvConfig env;
  int same_size = 0;
  for (uint64_t train_seed : {0, 1, 2, 42}) {
    for (int i = 0; i < 10000; ++i) {
      const LayoutSpec ls = TrainLayoutSpec(env, train_seed, i);
      // THEN no generator seed is shared
      ASSERT_EQ(test_seeds.count(ls.seed), 0u) << "train seed " << train_seed << " layout " << i;
      // AND a train plan of a test plan's size is a different plan
      for (const auto& [ts, grid] : tests) {
        if (ts.rows != ls.rows || ts.cols != ls.cols) continue;
        ++same_size;
        ASSERT_NE(GenerateFloorPlan(ls.rows, ls.cols, ls.seed).raw(), grid.raw());
      }
    }
  }
  EXPECT_GT(same_size, 0);  // the size check did compare some plans
}

TEST(MapGen, PlacementsKeepStartsOutsideTheWeakRadiusAndReachable) {
  const proto::SignalConfig signal;
  BfsScratch scratch;
  for (int drones : {1, 2, 4, 8}) {
    for (uint64_t seed = 0; seed < 10; ++seed) {
      // GIVEN a plan WHEN placing `drones` starts
      const Grid g = GenerateFloorPlan(24 + int(seed) * 4, 40, seed);
      std::mt19937_64 rng(seed);
      Scenario s;
      ASSERT_TRUE(PlaceScenario(g, drones, rng, &s)) << drones << " seed " << seed;
      // THEN the target is free and every start is free, distinct, silent and reachable
      ASSERT_EQ(int(s.starts.size()), drones);
      EXPECT_TRUE(g.IsFree(s.target));
      const std::vector<int> from_target = BfsDistances(g, s.target);
      BfsDistances(g, std::span<const Cell>(s.starts.data(), 1), &scratch);
      for (int d = 0; d < drones; ++d) {
        const Cell c = s.starts[size_t(d)];
        EXPECT_TRUE(g.IsFree(c));
        EXPECT_GT(Distance(c, s.target), signal.weak_radius());
        EXPECT_EQ(SignalStrength(Distance(c, s.target), signal), 0.f);
        EXPECT_GT(from_target[size_t(g.Index(c))], 0);
        EXPECT_EQ(std::count(s.starts.begin(), s.starts.end(), c), 1);
        // AND the swarm starts together, a few moves from drone 0
        EXPECT_LE(scratch.dist[size_t(g.Index(c))], 4) << "drone " << d;
      }
      EXPECT_GT(OracleSteps(s, drones, proto::DetectionConfig()), 0);
    }
  }
}

TEST(MapGen, PlacementIsDeterministicGivenTheRng) {
  const Grid g = GenerateFloorPlan(30, 40, 11);
  std::mt19937_64 a(3), b(3);
  Scenario x, y;
  ASSERT_TRUE(PlaceScenario(g, 4, a, &x));
  ASSERT_TRUE(PlaceScenario(g, 4, b, &y));
  EXPECT_EQ(x.target, y.target);
  EXPECT_EQ(x.starts, y.starts);
  EXPECT_EQ(x.grid.raw(), g.raw());
}

TEST(MapGen, PlacementFailsWhenNoCellIsOutsideTheWeakRadius) {
  // GIVEN an open 5x5 room: every cell is within 6 of every other
  const Grid g(5, 5);
  std::mt19937_64 rng(1);
  Scenario s;
  // THEN no placement exists, and the call says so instead of looping
  EXPECT_FALSE(PlaceScenario(g, 1, rng, &s));
}

TEST(MapGen, AddStartsNearKeepsExistingStarts) {
  // GIVEN a scenario with two starts in an open area far from the target
  Scenario s;
  s.grid = GenerateFloorPlan(30, 60, 2);
  std::mt19937_64 rng(8);
  ASSERT_TRUE(PlaceScenario(s.grid, 2, rng, &s));
  const std::vector<Cell> before = s.starts;
  BfsScratch scratch;
  // WHEN extending it to 6 drones
  ASSERT_TRUE(AddStartsNear(6, rng, &s, PlacementOptions{}, &scratch));
  // THEN the first two are unchanged and the new ones are distinct and silent
  ASSERT_EQ(s.starts.size(), 6u);
  EXPECT_EQ(s.starts[0], before[0]);
  EXPECT_EQ(s.starts[1], before[1]);
  for (Cell c : s.starts) {
    EXPECT_EQ(std::count(s.starts.begin(), s.starts.end(), c), 1);
    EXPECT_GT(Distance(c, s.target), 6.0);
  }
  // AND asking for fewer than there are is a no-op
  EXPECT_TRUE(AddStartsNear(3, rng, &s, PlacementOptions{}, &scratch));
  EXPECT_EQ(s.starts.size(), 6u);
}

}  // namespace
}  // namespace uavloc
