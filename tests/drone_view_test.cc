// Reward and observation of one drone (agent/drone_view.h, DESIGN §2 table).
#include "agent/drone_view.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <vector>
#include <stdexcept>

#include "common/map_io.h"
#include "world/world.h"

namespace uavloc {
namespace {

// A reading on a 5x5 map at `pos`, flying, nothing around.
SensorReading At(Cell pos, float signal = 0.f) {
  SensorReading r;
  r.position = pos;
  r.signal = signal;
  r.map_rows = 5;
  r.map_cols = 5;
  r.step = 1;
  return r;
}

// Drone 1's visits reaching drone 0's view the way they do in a swarm: as a
// full-state MapDelta from drone 1's own replica of the rows x cols map.
void MergePeerVisits(DroneView& v, int rows, int cols, std::initializer_list<Cell> visits) {
  MapReplica peer;
  peer.Reset(rows, cols, 2, 1, 0);
  for (const Cell c : visits) peer.RecordVisit(c);
  MapDelta d;
  peer.TakeDelta(&d, true);
  ASSERT_TRUE(v.replica().Merge(d));
}

TEST(DroneView, RewardTable) {
  const proto::EnvConfig env;  // DESIGN §2 defaults
  struct Case {
    const char* row;
    int prior_visits;  // visits of the destination before the move
    float signal;
    int neighbours;  // quadrant flags set (from NE on)
    bool crashed, out, success, localized, truncated;
    float reward;
  };
  const Case cases[] = {
      {"state 0, no signal: +2", 0, 0.f, 0, false, false, false, false, false, 2.f},
      {"state 0: +2 + 250 s", 0, 0.5f, 0, false, false, false, false, false, 2.f + 125.f},
      {"state 2 (visited once): 0", 1, 0.5f, 0, false, false, false, false, false, 0.f},
      {"state 3 (twice): -1", 2, 0.5f, 0, false, false, false, false, false, -1.f},
      {"state 4 (three times): -4", 3, 0.f, 0, false, false, false, false, false, -4.f},
      {"state 4 (many): -4", 7, 0.f, 0, false, false, false, false, false, -4.f},
      {"crash: -50 only", 0, 0.9f, 1, true, true, false, false, false, -50.f},
      {"already out: 0", 0, 0.9f, 0, false, true, false, false, false, 0.f},
      {"neighbour: -2", 0, 0.f, 1, false, false, false, false, false, 0.f},
      {"two neighbours: -2 once", 2, 0.f, 2, false, false, false, false, false, -3.f},
      {"finder: exactly +1000", 0, 0.8f, 1, false, false, true, true, false, 1000.f},
      {"other drone on success: step + 1000", 0, 0.2f, 0, false, false, true, false, false,
       2.f + 50.f + 1000.f},
      {"other drone revisiting on success", 3, 0.f, 1, false, false, true, false, false,
       -4.f - 2.f + 1000.f},
      {"truncated: the step reward", 1, 0.f, 0, false, false, false, false, true, 0.f},
  };
  const Cell c{2, 2};
  for (const Case& k : cases) {
    // GIVEN the destination visited `prior_visits` times in the replica
    DroneView v(env, true);
    v.OnReset(At({0, 0}), 2, 0);
    for (int i = 0; i < k.prior_visits; ++i) v.replica().RecordVisit(c);
    SensorReading r = At(c, k.signal);
    for (int q = 0; q < k.neighbours; ++q) r.neighbour[size_t(q)] = 1;
    r.crashed = k.crashed;
    r.active = !k.out;
    r.success = k.success;
    r.localized = k.localized;
    r.truncated = k.truncated;
    r.done = k.success || k.truncated || k.out;
    // WHEN the step's reading arrives THEN the reward is the table's
    EXPECT_FLOAT_EQ(v.OnStep(r), k.reward) << k.row;
    // and a flying drone's visit is recorded after the reward, an out one's not
    EXPECT_EQ(v.replica().TotalVisits(c), k.prior_visits + (k.out ? 0 : 1)) << k.row;
  }
}

TEST(DroneView, RevisitsPayLessEachTime) {
  DroneView v(proto::EnvConfig{}, false);
  v.OnReset(At({2, 2}), 1, 0);  // the start counts as one visit
  const float expect[] = {0.f, -1.f, -4.f, -4.f};
  for (float e : expect) EXPECT_FLOAT_EQ(v.OnStep(At({2, 2}, 0.4f)), e);
  EXPECT_FLOAT_EQ(v.OnStep(At({2, 3}, 0.4f)), 2.f + 100.f);
}

TEST(DroneView, ObservationSlots) {
  // GIVEN a world where drone 0 at (1,1) has a wall N of it, drone 1 two cells E
  Scenario s;
  s.name = s.layout = "obs";
  s.grid = ParseLayoutRows({"#####", ".....", ".#...", ".....", "....."}, "obs");
  s.target = {1, 4};
  s.starts = {{1, 1}, {1, 3}};
  World w(proto::EnvConfig{});
  w.Reset(s, 2, 0);
  DroneView v(proto::EnvConfig{}, true);
  const SensorReading& r = w.readings()[0];
  v.OnReset(r, 2, 0);
  // drone 1's visits arrive through the shared map: (1,2) twice, (2,2) three times
  ASSERT_NO_FATAL_FAILURE(MergePeerVisits(v, 5, 5, {{1, 2}, {1, 2}, {2, 2}, {2, 2}, {2, 2}}));
  std::vector<float> obs(21, -9.f);
  v.Observe(r, obs);
  // THEN: obstacles N NE E SE S SW W NW; states / 4 in the same order; signal; quadrants
  const float q = 0.25f;
  const float expect[21] = {1,
                            1,
                            0,
                            0,
                            1,
                            0,
                            0,
                            1,  // N, NE, NW are wall; S (2,1) is '#'
                            1 * q,
                            1 * q,
                            3 * q,
                            4 * q,
                            1 * q,
                            0,
                            0,
                            1 * q,                   // E (1,2) visited twice, SE (2,2) 3x
                            float(1.0 - 3.0 / 6.0),  // d = 3 to (1,4)
                            0,
                            0,
                            0,
                            1};  // drone 1 at dx = 2, dy = 0: SE
  for (int i = 0; i < 21; ++i) EXPECT_FLOAT_EQ(obs[size_t(i)], expect[i]) << "slot " << i;
  // Without neighbour inputs only the first 17 slots are written.
  DroneView solo(proto::EnvConfig{}, false);
  solo.OnReset(r, 2, 0);
  std::vector<float> o17(21, -9.f);
  solo.Observe(r, o17);
  EXPECT_EQ(solo.obs_dim(), 17);
  EXPECT_FLOAT_EQ(o17[16], expect[16]);
  EXPECT_FLOAT_EQ(o17[17], -9.f);
  EXPECT_FLOAT_EQ(o17[10], 0.f);  // E: unknown in its own replica
}

// Coverage inputs on a 1 x 9 corridor, weak radius 2: a visit at column v rules
// out columns v-2 .. v+2; input E is the 1/d-weighted share of columns 1..8
// (d = column) still open.
TEST(DroneView, CoverageInputsShareOfOpenMapPerDirection) {
  proto::EnvConfig env;
  env.set_coverage_inputs(true);
  env.mutable_signal()->set_weak_radius(2.f);
  SensorReading r = At({0, 0});
  r.map_rows = 1;
  r.map_cols = 9;
  DroneView v(env, false);
  ASSERT_EQ(v.obs_dim(), 25);
  v.OnReset(r, 2, 0);
  std::vector<float> obs(25, -9.f);
  v.Observe(r, obs);
  float all = 0, open = 0;
  for (int d = 1; d <= 8; ++d) all += 1.f / float(d);
  for (int d = 3; d <= 8; ++d) open += 1.f / float(d);
  const int kE = 2;
  for (int k = 0; k < 8; ++k) {
    // THEN only E has cells; its share is columns 3..8 (own visit rules out 0..2)
    EXPECT_FLOAT_EQ(obs[size_t(17 + k)], k == kE ? open / all : 0.f) << kMoveName[size_t(k)];
  }
  // WHEN a peer's visit to column 6 arrives (rules out 4..8), only column 3
  // stays open; once the drone senses an obstacle there, nothing does
  ASSERT_NO_FATAL_FAILURE(MergePeerVisits(v, 1, 9, {{0, 6}}));
  v.Observe(r, obs);
  const float open_col3 = 1.f / 3.f;
  EXPECT_FLOAT_EQ(obs[17 + kE], open_col3 / all);
  std::array<uint8_t, kNumActions> wall{};
  wall[size_t(kE)] = 1;
  v.replica().RecordSensing({0, 2}, wall);  // obstacle at (0, 3)
  v.Observe(r, obs);
  EXPECT_FLOAT_EQ(obs[17 + kE], 0.f);
}

// With neighbour inputs too: coverage in [17, 25), quadrant flags in [25, 29).
TEST(DroneView, CoverageThenQuadrantFlags) {
  proto::EnvConfig env;
  env.set_coverage_inputs(true);
  EXPECT_EQ(ObsDim(true, true), 29);
  EXPECT_EQ(InputGroupsOfWidth(17), (InputGroups{false, false, false}));
  EXPECT_EQ(InputGroupsOfWidth(21), (InputGroups{true, false, false}));
  EXPECT_EQ(InputGroupsOfWidth(25), (InputGroups{false, true, false}));
  EXPECT_EQ(InputGroupsOfWidth(29), (InputGroups{true, true, false}));
  EXPECT_EQ(InputGroupsOfWidth(33), (InputGroups{false, true, true}));
  EXPECT_EQ(InputGroupsOfWidth(37), (InputGroups{true, true, true}));
  EXPECT_THROW(InputGroupsOfWidth(18), std::invalid_argument);
  DroneView v(env, true);
  ASSERT_EQ(v.obs_dim(), 29);
  SensorReading r = At({2, 2});
  r.neighbour = {0, 1, 0, 1};
  v.OnReset(r, 2, 0);
  std::vector<float> obs(29, -9.f);
  v.Observe(r, obs);
  // 5 x 5, weak radius 6: the start visit rules out every cell
  for (int k = 17; k < 25; ++k) EXPECT_FLOAT_EQ(obs[size_t(k)], 0.f) << "slot " << k;
  EXPECT_FLOAT_EQ(obs[25], 0.f);
  EXPECT_FLOAT_EQ(obs[26], 1.f);
  EXPECT_FLOAT_EQ(obs[27], 0.f);
  EXPECT_FLOAT_EQ(obs[28], 1.f);
  // The explicit flag overrides env.coverage_inputs.
  DroneView plain(env, InputGroups{});
  EXPECT_EQ(plain.obs_dim(), 17);
  EXPECT_FALSE(plain.coverage_inputs());
}

// An offset counts for the nearest of the 8 directions: (-3, +1) is N (18.4°
// off), (-3, +2) is NE (11.3° off).
TEST(DroneView, CoverageSectorsAreNearestDirection) {
  proto::EnvConfig env;
  env.set_coverage_inputs(true);
  env.mutable_signal()->set_weak_radius(0.5f);  // a visit rules out its own cell only
  SensorReading r = At({3, 3});
  r.map_rows = 7;
  r.map_cols = 7;
  for (const Cell peer_visit : {Cell{0, 4}, Cell{0, 5}}) {
    DroneView v(env, false);
    v.OnReset(r, 2, 0);
    ASSERT_NO_FATAL_FAILURE(MergePeerVisits(v, 7, 7, {peer_visit}));
    std::vector<float> obs(25, -9.f);
    v.Observe(r, obs);
    const int hit = peer_visit.col == 4 ? 0 : 1;  // N or NE
    for (int k = 0; k < 8; ++k) {
      if (k == hit) EXPECT_LT(obs[size_t(17 + k)], 1.f) << kMoveName[size_t(k)];
      else EXPECT_FLOAT_EQ(obs[size_t(17 + k)], 1.f) << kMoveName[size_t(k)];
    }
  }
}

// Sweep inputs on a rows x cols map, weak radius 0.5 (a visit rules out its own
// cell only), so the test decides which cells are still open.
class SweepInputs : public ::testing::Test {
 protected:
  static constexpr int kE = 2, kSE = 3, kS = 4, kW = 6;
  SweepInputs() {
    env_.set_coverage_inputs(true);
    env_.set_sweep_inputs(true);
    env_.mutable_signal()->set_weak_radius(0.5f);
  }
  // Resets `v` with the drone at `at`, visits every cell except `open` and
  // `walls`, senses `walls`; returns the 8 sweep inputs.
  std::vector<float> SweepAfter(DroneView& v, int rows, int cols, Cell at, std::vector<Cell> open,
                                std::vector<Cell> walls = {}) {
    reading_ = At(at);
    reading_.map_rows = rows;
    reading_.map_cols = cols;
    v.OnReset(reading_, 1, 0);
    const auto in = [](const std::vector<Cell>& cells, Cell c) {
      return std::find(cells.begin(), cells.end(), c) != cells.end();
    };
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        if (!in(open, {r, c}) && !in(walls, {r, c})) v.replica().RecordVisit({r, c});
    for (const Cell w : walls) {
      // Sensed from a free neighbour: the obstacle flag of the move from there to w.
      for (int a = 0; a < kNumActions; ++a) {
        const Cell from{w.row - kMoveRow[size_t(a)], w.col - kMoveCol[size_t(a)]};
        if (from.row < 0 || from.row >= rows || from.col < 0 || from.col >= cols || in(walls, from))
          continue;
        std::array<uint8_t, kNumActions> flags{};
        flags[size_t(a)] = 1;
        v.replica().RecordSensing(from, flags);
        if (from == at) reading_.obstacle[size_t(a)] = 1;  // what the drone itself senses
      }
    }
    std::vector<float> obs(size_t(v.obs_dim()), -9.f);
    v.Observe(reading_, obs);
    return {obs.begin() + 25, obs.begin() + 33};
  }
  static std::vector<float> Moves(std::initializer_list<int> moves) {
    std::vector<float> want(8, 0.f);
    for (const int a : moves) want[size_t(a)] = 1.f;
    return want;
  }
  proto::EnvConfig env_;
  SensorReading reading_;
};

// A 1 x 30 corridor, the drone at column 10. West: one open cell at column 0
// (10 moves away, the nearest open cell). East: columns 22..29 open. The best
// goal west scores 1 / 7 (column 4 sees column 0 in its box); column 25 scores
// 8 / 16. More open cells per move beat the nearest open cell.
TEST_F(SweepInputs, MostOpenCellsPerMoveNotNearest) {
  DroneView v(env_, false);
  ASSERT_EQ(v.obs_dim(), 33);
  std::vector<Cell> open{{0, 0}};
  for (int c = 22; c < 30; ++c) open.push_back({0, c});
  EXPECT_EQ(SweepAfter(v, 1, 30, {0, 10}, open), Moves({kE}));
  // With only column 0 open the way is west.
  EXPECT_EQ(SweepAfter(v, 1, 30, {0, 10}, {{0, 0}}), Moves({kW}));
}

// Sensed walls at (0, 1) and (1, 1) on a 3 x 20 map, open cells at the east end:
// E and SE would crash, the first move is S (then SE past the wall).
TEST_F(SweepInputs, AroundSensedWalls) {
  DroneView v(env_, false);
  const std::vector<Cell> open{{0, 19}, {1, 19}, {2, 19}};
  EXPECT_EQ(SweepAfter(v, 3, 20, {0, 0}, open, {{0, 1}, {1, 1}}), Moves({kS}));
  // Without the walls the goal straight east is reached by E or SE; ties go to
  // the first move in action order.
  const std::vector<float> free = SweepAfter(v, 3, 20, {0, 0}, open);
  EXPECT_FLOAT_EQ(free[size_t(kE)] + free[size_t(kSE)], 1.f);
}

// Nothing open, or nothing open reachable (walls at (0, 1) and (1, 0) leave only
// the diagonal squeeze SE, which crashes): every sweep input is 0.
TEST_F(SweepInputs, ZeroWhenNothingIsLeft) {
  DroneView v(env_, false);
  EXPECT_EQ(SweepAfter(v, 3, 20, {0, 0}, {}), Moves({}));
  EXPECT_EQ(SweepAfter(v, 3, 20, {0, 0}, {{2, 19}}, {{0, 1}, {1, 0}}), Moves({}));
  // The search buffers are reused across steps and episodes without stale state.
  EXPECT_EQ(SweepAfter(v, 1, 30, {0, 10}, {{0, 0}}), Moves({kW}));
}

// With neighbour inputs the quadrant flags follow the sweep inputs: [33, 37).
TEST_F(SweepInputs, ThenQuadrantFlags) {
  DroneView v(env_, true);
  ASSERT_EQ(v.obs_dim(), 37);
  EXPECT_EQ(SweepAfter(v, 1, 30, {0, 10}, {{0, 0}}), Moves({kW}));
  reading_.neighbour = {1, 0, 0, 1};
  std::vector<float> obs(37, -9.f);
  v.Observe(reading_, obs);
  EXPECT_EQ(std::vector<float>(obs.begin() + 25, obs.begin() + 33), Moves({kW}));
  EXPECT_EQ(std::vector<float>(obs.begin() + 33, obs.end()), (std::vector<float>{1, 0, 0, 1}));
}

// Sweep inputs without coverage inputs are refused.
TEST(DroneView, SweepInputsNeedCoverageInputs) {
  proto::EnvConfig env;
  env.set_sweep_inputs(true);
  EXPECT_THROW(DroneView(env, false), std::invalid_argument);
}

// Every width an observation can have maps back to its input groups; others are refused.
TEST(DroneView, InputGroupsOfWidth) {
  EXPECT_EQ(InputGroupsOfWidth(17), (InputGroups{false, false, false}));
  EXPECT_EQ(InputGroupsOfWidth(29), (InputGroups{true, true, false}));
  EXPECT_EQ(InputGroupsOfWidth(33), (InputGroups{false, true, true}));
  EXPECT_EQ(InputGroupsOfWidth(37), (InputGroups{true, true, true}));
  EXPECT_THROW(InputGroupsOfWidth(18), std::invalid_argument);
}

TEST(DroneView, ResetCountsStartAndSensing) {
  Scenario s;
  s.name = s.layout = "r";
  s.grid = ParseLayoutRows({"...", ".#.", "..."}, "r");
  s.target = {2, 2};
  s.starts = {{0, 0}};
  World w(proto::EnvConfig{});
  w.Reset(s, 1, 4);
  DroneView v(proto::EnvConfig{}, false);
  v.OnReset(w.readings()[0], 1, 0);
  EXPECT_EQ(v.replica().State({0, 0}), kVisited1);
  EXPECT_EQ(v.replica().State({1, 1}), kObstacle);
  EXPECT_EQ(v.replica().State({0, 1}), kUnknown);
  EXPECT_EQ(v.replica().episode(), 4);
  EXPECT_EQ(v.replica().rows(), 3);
}

}  // namespace
}  // namespace uavloc
