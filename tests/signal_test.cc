// The signal model and the detection rule (common/sensing/signal.h, DESIGN §2).
#include "common/sensing/signal.h"

#include <gtest/gtest.h>

#include "common/map/map_io.h"

namespace uavloc {
namespace {

TEST(Signal, StrengthFallsLinearlyToZeroAtWeakRadius) {
  // GIVEN the default signal config (weak radius 6)
  const proto::SignalConfig cfg;
  struct Case {
    double d;
    float s;
  };
  const Case cases[] = {{0, 1.f}, {1, 5.f / 6}, {3, 0.5f}, {5.999, 0.000166f}, {6, 0.f}, {9, 0.f}};
  for (const Case& c : cases) {
    // WHEN the strength is measured at distance d THEN it is max(0, 1 - d / 6)
    EXPECT_NEAR(SignalStrength(c.d, cfg), c.s, 1e-5) << "d=" << c.d;
  }
}

TEST(Signal, SectionsAndQuantizedStrength) {
  const proto::SignalConfig cfg;
  struct Case {
    double d;
    Section sec;
    float q;
  };
  const Case cases[] = {{0, Section::kStrong, 1.f},         {1, Section::kStrong, 1.f},
                        {1.5, Section::kModerate, 2 / 3.f}, {3, Section::kModerate, 2 / 3.f},
                        {3.2, Section::kWeak, 1 / 3.f},     {6, Section::kWeak, 1 / 3.f},
                        {6.1, Section::kNone, 0.f}};
  for (const Case& c : cases) {
    EXPECT_EQ(SignalSection(c.d, cfg), c.sec) << "d=" << c.d;
    EXPECT_FLOAT_EQ(QuantizedStrength(SignalSection(c.d, cfg)), c.q) << "d=" << c.d;
  }
}

// A map from rows of '.' free / '#' obstacle (no border walls unless drawn).
Grid Map(std::vector<std::string> rows) { return ParseLayoutRows(rows, "test"); }

TEST(Signal, LineOfSightBlockedOnlyByEnteringAnObstacle) {
  // GIVEN maps with single obstacles near the segment (0,0)-(2,2)
  struct Case {
    std::vector<std::string> rows;
    Cell a, b;
    bool clear;
    const char* why;
  };
  const Case cases[] = {
      {{"...", "...", "..."}, {0, 0}, {2, 2}, true, "open"},
      {{"...", ".#.", "..."}, {0, 0}, {2, 2}, false, "centre cell on the diagonal"},
      {{".#.", "#..", "..."}, {0, 0}, {2, 2}, true, "only corners touched"},
      {{".#.", "...", "..."}, {0, 0}, {0, 2}, false, "straight through a wall"},
      {{"...", "#..", "..."}, {0, 0}, {0, 2}, true, "wall beside the row"},
      {{".#.", "...", "..."}, {0, 0}, {1, 2}, false, "knight-like segment enters (0,1)"},
      {{"...", "...", ".#."}, {0, 0}, {1, 2}, true, "obstacle below the segment"},
      {{"...", ".#.", "..."}, {2, 2}, {0, 0}, false, "symmetric"},
  };
  for (const Case& c : cases) {
    // WHEN line of sight is tested THEN only entering an obstacle interior blocks it
    EXPECT_EQ(LineOfSight(Map(c.rows), c.a, c.b), c.clear) << c.why;
    EXPECT_EQ(LineOfSight(Map(c.rows), c.b, c.a), c.clear) << c.why << " (reversed)";
  }
}

TEST(Signal, LocalizesNearThroughWallsAndFarOnlyWithSight) {
  const proto::DetectionConfig det;  // near 1.5, line of sight 3
  const Grid open =
      Map({".......", ".......", ".......", ".......", ".......", ".......", "......."});
  const Grid wall =
      Map({".......", ".......", ".......", "###.###", ".......", ".......", "......."});
  const Cell target{4, 3};
  struct Case {
    const Grid* g;
    Cell drone;
    bool found;
    const char* why;
  };
  const Case cases[] = {
      {&open, {3, 3}, true, "adjacent"},
      {&wall, {5, 4}, true, "diagonal neighbour, 1.41"},
      {&open, {1, 3}, true, "3 cells, clear"},
      {&wall, {1, 3}, true, "3 cells through the doorway"},
      {&wall, {2, 2}, false, "2.24 cells behind the wall"},
      {&open, {2, 2}, true, "2.24 cells, clear"},
      {&open, {1, 2}, false, "3.16 cells: beyond line-of-sight range"},
      {&open, {4, 0}, true, "exactly 3 cells"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(Localizes(*c.g, c.drone, target, det), c.found) << c.why;
  }
}

}  // namespace
}  // namespace uavloc
