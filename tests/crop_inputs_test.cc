// env.crop_inputs: the replica in a 15 x 15 window centred on the drone, after
// the score inputs (agent/view/drone_view.h), 3 numbers per cell.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "agent/view/drone_view.h"
#include "common/config.h"
#include "common/map/map_replica.h"
#include "tests/drone_view_fixtures.h"
#include "world/world.h"

namespace uavloc {
namespace {

// Whether a replica rules `c` out, worked out here from its visits (the
// coverage inputs' rule: a visit within signal.weak_radius).
bool RuledOut(const MapReplica& m, Cell c, float radius) {
  for (int r = 0; r < m.rows(); ++r)
    for (int k = 0; k < m.cols(); ++k)
      if (m.TotalVisits({r, k}) > 0 &&
          float((r - c.row) * (r - c.row) + (k - c.col) * (k - c.col)) <= radius * radius)
        return true;
  return false;
}

// GIVEN two drones exchanging deltas in the two rooms, one flying east and
// one south, WHEN drone 0 observes at every step THEN its crop shows, cell by
// cell, the known walls and the cells off the map, the candidates (neither a
// wall nor near a visit), and drone 1 where the world has it; its own cell is
// no candidate; and every other column is that of a view without the crop,
// the quadrant flags moving past the 675 new inputs.
TEST(CropInputs, ShowTheReplicaAroundTheDrone) {
  Scenario s = TwoRooms();
  s.starts = {{1, 1}, {1, 9}};
  proto::EnvConfig env = BeliefInputsEnv();
  env.set_crop_inputs(true);
  World w(env);
  w.Reset(s, 2, 0);
  std::vector<DroneView> with(2, DroneView(env, true));
  DroneView without(BeliefInputsEnv(), true);
  ASSERT_EQ(with[0].obs_dim(), 37 + kCropObsDim);
  for (int d = 0; d < 2; ++d) with[size_t(d)].OnReset(w.readings()[size_t(d)], 2, d);
  without.OnReset(w.readings()[0], 2, 0);
  const auto exchange = [&] {
    MapDelta delta;
    for (int d = 0; d < 2; ++d) {
      with[size_t(d)].replica().TakeDelta(&delta, false);
      with[size_t(1 - d)].replica().Merge(delta);
      if (d == 1) without.replica().Merge(delta);
    }
    without.replica().TakeDelta(&delta, false);
  };
  exchange();
  const float radius = env.signal().weak_radius();
  std::vector<float> a(size_t(with[0].obs_dim())), b(37);
  int peers_seen = 0, walls_seen = 0, candidates = 0;
  for (int step = 0; step < 8 && !w.readings()[0].done; ++step) {
    const SensorReading& r = w.readings()[0];
    with[0].Observe(r, a);
    without.Observe(r, b);
    for (int i = 0; i < 33; ++i) ASSERT_EQ(a[size_t(i)], b[size_t(i)]) << step << " " << i;
    for (int q = 0; q < 4; ++q) ASSERT_EQ(a[size_t(33 + kCropObsDim + q)], b[size_t(33 + q)]);
    const MapReplica& m = with[0].replica();
    const Cell peer = w.readings()[1].position;
    for (int dr = -kCropRadius; dr <= kCropRadius; ++dr)
      for (int dc = -kCropRadius; dc <= kCropRadius; ++dc) {
        const Cell c{r.position.row + dr, r.position.col + dc};
        const size_t at = size_t(33 + ((dr + kCropRadius) * kCropSide + dc + kCropRadius) * 3);
        const bool wall = m.State(c) == kObstacle;  // off the map included
        const bool candidate = !wall && !RuledOut(m, c, radius);
        ASSERT_EQ(a[at], wall ? 1.f : 0.f) << step << " " << dr << "," << dc;
        ASSERT_EQ(a[at + 1], candidate ? 1.f : 0.f) << step << " " << dr << "," << dc;
        const bool is_peer = c.row == peer.row && c.col == peer.col;
        ASSERT_EQ(a[at + 2], is_peer ? 1.f : 0.f) << step << " " << dr << "," << dc;
        peers_seen += is_peer;
        walls_seen += wall && m.rows() > c.row && c.row >= 0 && c.col >= 0 && m.cols() > c.col;
        candidates += candidate;
      }
    EXPECT_EQ(a[size_t(33 + (kCropRadius * kCropSide + kCropRadius) * 3 + 1)], 0.f);
    const std::vector<int> moves = {2, 4};  // east, south
    w.Step(moves);
    for (int d = 0; d < 2; ++d) with[size_t(d)].OnStep(w.readings()[size_t(d)]);
    without.OnStep(w.readings()[0]);
    exchange();
  }
  EXPECT_GT(peers_seen, 3);  // drone 1 starts 8 columns away, within the window after a step
  EXPECT_GT(walls_seen, 0);
  EXPECT_GT(candidates, 0);
}

// Widths with the crop map back to their groups; a 61-input policy widened
// by the crop keeps its columns, the quadrant flags moving past it; the
// config refuses the crop without coverage inputs, naming the field.
TEST(CropInputs, WidthsWideningAndConfig) {
  EXPECT_EQ(InputGroupsOfWidth(25 + kCropObsDim),
            (InputGroups{false, true, false, false, false, true}));
  EXPECT_EQ(InputGroupsOfWidth(61 + kCropObsDim),
            (InputGroups{true, true, true, true, true, true}));
  EXPECT_THROW(InputGroupsOfWidth(21 + kCropObsDim), std::invalid_argument);
  const std::vector<int> cols = InputColumnsIn(InputGroupsOfWidth(61), InputGroupsOfWidth(736));
  ASSERT_EQ(cols.size(), 61u);
  for (int i = 0; i < 57; ++i) EXPECT_EQ(cols[size_t(i)], i);
  for (int i = 57; i < 61; ++i) EXPECT_EQ(cols[size_t(i)], i + kCropObsDim);
  EXPECT_THROW(InputColumnsIn(InputGroupsOfWidth(736), InputGroupsOfWidth(61)),
               std::invalid_argument);
  try {
    LoadConfig("", {"env.crop_inputs=true"});
    ADD_FAILURE() << "expected an error naming env.crop_inputs";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("env.crop_inputs needs env.coverage_inputs"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(LoadConfig("", {"env.coverage_inputs=true", "env.crop_inputs=true"}));
  EXPECT_THROW(DroneView(proto::EnvConfig{}, InputGroups{false, false, false, false, false, true}),
               std::invalid_argument);
}

}  // namespace
}  // namespace uavloc
