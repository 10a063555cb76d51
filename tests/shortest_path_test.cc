// BFS distances and the oracle on hand-made maps (DESIGN §2 move rules).
#include "common/map/shortest_path.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace uavloc {
namespace {

// '#' obstacle, anything else free; 'T' target, digits '0'..'9' starts in
// numeric order.
Scenario Parse(const std::vector<std::string>& rows) {
  Scenario s;
  s.name = "hand";
  s.grid = Grid(int(rows.size()), int(rows[0].size()));
  std::vector<std::pair<int, Cell>> starts;
  for (int r = 0; r < s.grid.rows(); ++r) {
    for (int c = 0; c < s.grid.cols(); ++c) {
      const char ch = rows[r][c];
      s.grid.SetObstacle({r, c}, ch == '#');
      if (ch == 'T') s.target = {r, c};
      if (ch >= '0' && ch <= '9') starts.push_back({ch - '0', {r, c}});
    }
  }
  std::sort(starts.begin(), starts.end(), [](auto& a, auto& b) { return a.first < b.first; });
  for (auto& [k, c] : starts) s.starts.push_back(c);
  return s;
}

TEST(ShortestPath, OpenGridDistanceIsChebyshev) {
  // GIVEN an open 7x9 grid WHEN searching from (3, 4)
  const Scenario s = Parse(
      {".........", ".........", ".........", ".........", ".........", ".........", "........."});
  const std::vector<int> d = BfsDistances(s.grid, Cell{3, 4});
  // THEN every cell is max(|dr|, |dc|) moves away (diagonals cost 1)
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 9; ++c) {
      EXPECT_EQ(d[s.grid.Index({r, c})], std::max(std::abs(r - 3), std::abs(c - 4)))
          << r << "," << c;
    }
  }
}

TEST(ShortestPath, DiagonalSqueezeIsBlocked) {
  // GIVEN two obstacles touching at a corner, with the only gap diagonal
  const Scenario s = Parse({
      "0#...",
      "#....",
      ".....",
  });
  // WHEN searching from the corner cell (0, 0)
  const std::vector<int> d = BfsDistances(s.grid, Cell{0, 0});
  // THEN nothing is reachable: the diagonal move to (1, 1) squeezes between walls
  EXPECT_EQ(d[s.grid.Index({1, 1})], -1);
  EXPECT_EQ(d[s.grid.Index({0, 0})], 0);
  EXPECT_EQ(d[s.grid.Index({0, 1})], -1);  // obstacles are -1 too
}

TEST(ShortestPath, DiagonalPastOneObstacleIsAllowed) {
  // GIVEN one obstacle beside the diagonal
  const Scenario s = Parse({
      "0#.",
      "...",
  });
  const std::vector<int> d = BfsDistances(s.grid, Cell{0, 0});
  // THEN the diagonal move (0,0)->(1,1) is legal (only one side blocked)
  EXPECT_EQ(d[s.grid.Index({1, 1})], 1);
  EXPECT_EQ(d[s.grid.Index({0, 2})], 2);
}

TEST(ShortestPath, WallForcesDetourThroughDoor) {
  // GIVEN a wall with a single doorway at the bottom
  const Scenario s = Parse({
      "..#..",
      "..#..",
      "..#..",
      ".....",
  });
  const std::vector<int> d = BfsDistances(s.grid, Cell{0, 0});
  // THEN (0, 4) is reached via (3, 2): 3 moves down-diagonal, then 3 up
  EXPECT_EQ(d[s.grid.Index({0, 4})], 6);
  EXPECT_EQ(d[s.grid.Index({3, 2})], 3);
}

TEST(ShortestPath, MultiSourceTakesNearestAndSkipsObstacles) {
  const Scenario s = Parse({"........#"});
  const std::vector<Cell> sources = {{0, 0}, {0, 7}, {0, 8}};  // (0, 8) is an obstacle
  BfsScratch scratch;
  const int reached = BfsDistances(s.grid, sources, &scratch);
  EXPECT_EQ(reached, 8);
  EXPECT_EQ(scratch.dist[3], 3);
  EXPECT_EQ(scratch.dist[5], 2);
  EXPECT_EQ(scratch.dist[8], -1);
  EXPECT_EQ(BfsDistances(s.grid, sources), scratch.dist);
}

TEST(ShortestPath, ConnectivityCountsFourConnectedRegions) {
  // GIVEN two regions that touch only diagonally (a squeeze) THEN not connected
  Scenario s = Parse({
      "..#",
      "##.",
  });
  BfsScratch scratch;
  EXPECT_FALSE(IsConnected(s.grid, &scratch));
  EXPECT_EQ(ReachableCount(s.grid, {0, 0}, &scratch), 2);
  // WHEN the squeeze is opened THEN one region
  s.grid.SetObstacle({0, 2}, false);
  EXPECT_TRUE(IsConnected(s.grid, &scratch));
  EXPECT_FALSE(IsConnected(Parse({"##"}).grid, &scratch));  // no free cell at all
}

TEST(ShortestPath, LocalizingCellsNeedLineOfSightBeyondNearRange) {
  // GIVEN the target behind a wall: (2, 0) is 2 cells away but the wall blocks it
  const Scenario s = Parse({
      "..T..",
      "#####",
      ".....",
  });
  proto::DetectionConfig det;  // near 1.5, LOS 3
  const std::vector<int> cells = LocalizingCells(s.grid, s.target, det);
  auto has = [&](Cell c) {
    return std::find(cells.begin(), cells.end(), s.grid.Index(c)) != cells.end();
  };
  // THEN the row of the target localizes (in view, d <= 2) and nothing below the wall
  EXPECT_TRUE(has({0, 0}));
  EXPECT_TRUE(has({0, 4}));
  EXPECT_TRUE(has({0, 2}));
  EXPECT_FALSE(has({2, 2}));  // d = 2 > 1.5 and the wall cuts the line of sight
  EXPECT_EQ(cells.size(), 5u);
}

TEST(ShortestPath, OracleIsFewestMovesToALocalizingCell) {
  struct Case {
    const char* what;
    std::vector<std::string> rows;
    int drones;
    int oracle;
  };
  const std::vector<Case> cases = {
      {"open corridor: 9 cells away, LOS 3 => 6 moves", {"0........T"}, 1, 6},
      {"second drone nearer", {"0.......1.....T"}, 2, 3},
      {"first drone only", {"0.......1.....T"}, 1, 11},
      {"start localizes already", {"0.T"}, 1, 0},
      {"walled off", {"0.#.T"}, 1, -1},
      // The wall ends above row 4: around it, (3, 3) is the first cell that
      // sees the target (d = 2.83 <= 3, clear line); row 4 takes 4 moves, +1.
      {"detour around a wall",
       {
           "0.#....",
           "..#..T.",
           "..#....",
           "..#....",
           ".......",
       },
       1,
       5},
  };
  proto::DetectionConfig det;
  BfsScratch scratch;
  for (const Case& c : cases) {
    const Scenario s = Parse(c.rows);
    EXPECT_EQ(OracleSteps(s, c.drones, det), c.oracle) << c.what;
    EXPECT_EQ(OracleSteps(s, c.drones, det, &scratch), c.oracle) << c.what;
  }
}

TEST(ShortestPath, OracleRejectsTooFewStarts) {
  const Scenario s = Parse({"0...T"});
  proto::DetectionConfig det;
  EXPECT_THROW(OracleSteps(s, 2, det), std::invalid_argument);
  EXPECT_THROW(OracleSteps(s, 0, det), std::invalid_argument);
}

}  // namespace
}  // namespace uavloc
