// The link model (env.links, common/sensing/links.h; docs/links.md): range,
// walls against the sensitivity, loss towards the edge, seeded draws that
// depend on nothing but their inputs, the world's SensorReading::heard, the
// in-process exchange honouring it, and the config's checks.
#include "common/sensing/links.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "agent/learned/delta_exchange.h"
#include "common/config.h"
#include "common/map/map_io.h"
#include "world/world.h"

namespace uavloc {
namespace {

// 5 x 21; a wall in column 10 except row 4.
Grid Corridor() {
  return ParseLayoutRows({"..........#..........",
                          "..........#..........",
                          "..........#..........",
                          "..........#..........",
                          "....................."},
                         "corridor");
}

proto::EnvConfig Links(float range, bool path_loss) {
  proto::EnvConfig env;
  env.mutable_links()->set_enabled(true);
  env.mutable_links()->set_range_cells(range);
  env.mutable_links()->set_path_loss(path_loss);
  return env;
}

TEST(Links, RangeWallsAndEdgeLoss) {
  const Grid g = Corridor();
  // GIVEN range only: certain when together, 1 - edge_loss at the edge, 0 beyond
  const LinkModel range(Links(8, false));
  EXPECT_DOUBLE_EQ(range.HearProbability(g, {0, 0}, {0, 0}), 1.0);
  EXPECT_DOUBLE_EQ(range.HearProbability(g, {0, 0}, {0, 8}), 0.5);
  EXPECT_DOUBLE_EQ(range.HearProbability(g, {0, 0}, {0, 4}), 1.0 - 0.5 * 0.25);
  EXPECT_EQ(range.HearProbability(g, {0, 0}, {0, 9}), 0.0);
  // WHEN path loss counts THEN each wall costs env.radio.wall_loss_db ...
  proto::EnvConfig env = Links(100, true);
  const LinkModel loss(env);
  EXPECT_NEAR(loss.ReceivedDbm(g, {0, 9}, {0, 11}) - loss.ReceivedDbm(g, {4, 9}, {4, 11}),
              -env.radio().wall_loss_db(), 1e-9);
  // ... 0 dBm - 40 dB - 30 log10(2 m) at two cells in the open
  EXPECT_NEAR(loss.ReceivedDbm(g, {4, 9}, {4, 11}), -40.0 - 30.0 * std::log10(2.0), 1e-9);
  // AND below the sensitivity nothing is heard: 11 walls' worth of loss
  env.mutable_radio()->set_wall_loss_db(50);
  EXPECT_EQ(LinkModel(env).HearProbability(g, {0, 9}, {0, 11}), 0.0);
  EXPECT_GT(LinkModel(env).HearProbability(g, {4, 9}, {4, 11}), 0.9);
}

TEST(Links, DrawsAreSeededAndOrderFree) {
  const Grid g = Corridor();
  const LinkModel m(Links(11, true));
  const std::vector<Cell> at = {{0, 0}, {0, 6}, {0, 12}, {4, 20}};
  const std::vector<uint8_t> active = {1, 1, 1, 0};
  std::vector<uint32_t> a(4), b(4), c(4);
  // GIVEN the same scenario seed, episode and step THEN the same masks
  m.Decide(g, at, active, 7, 3, 5, a);
  m.Decide(g, at, active, 7, 3, 5, b);
  EXPECT_EQ(a, b);
  // AND over many steps each link is up about as often as its probability says
  int up01 = 0, up10 = 0;
  const int steps = 4000;
  for (int s = 0; s < steps; ++s) {
    m.Decide(g, at, active, 7, 3, s, c);
    for (int r = 0; r < 4; ++r) EXPECT_EQ(c[size_t(r)] >> r & 1u, 0u) << "own bit";
    EXPECT_EQ(c[3], 0u) << "an inactive drone hears nobody";
    for (uint32_t mask : c) EXPECT_EQ(mask >> 3 & 1u, 0u) << "nobody hears an inactive drone";
    EXPECT_EQ(c[0] >> 2 & 1u, 0u) << "12 cells: beyond the range of 11";
    up01 += c[1] & 1u;
    up10 += c[0] >> 1 & 1u;
  }
  const double p = m.HearProbability(g, at[0], at[1]);
  EXPECT_GT(p, 0.5);
  EXPECT_LT(p, 1.0);
  EXPECT_NEAR(double(up01) / steps, p, 0.03);
  EXPECT_NEAR(double(up10) / steps, p, 0.03);
}

TEST(Links, WorldReadingsAndTheExchangeFollowThem) {
  Scenario s;
  s.name = "corridor";
  s.grid = Corridor();
  s.target = {2, 20};
  s.starts = {{0, 0}, {0, 2}, {0, 15}};
  proto::EnvConfig env = Links(6, false);
  env.mutable_links()->set_edge_loss(0);
  // GIVEN links of range 6: drones 0 and 1 hear each other, drone 2 nobody
  World w(env);
  w.Reset(s, 3, 0);
  EXPECT_EQ(w.readings()[0].heard, 0b010u);
  EXPECT_EQ(w.readings()[1].heard, 0b001u);
  EXPECT_EQ(w.readings()[2].heard, 0u);
  World off{proto::EnvConfig()};
  off.Reset(s, 3, 0);
  for (const SensorReading& r : off.readings()) EXPECT_EQ(r.heard, 0u);
  // WHEN the in-process exchange runs the reset's deltas
  std::vector<DroneView> views(3, DroneView(env, true));
  for (int d = 0; d < 3; ++d) views[size_t(d)].OnReset(w.readings()[size_t(d)], 3, d);
  DeltaExchange exchange(env, 3);
  std::mt19937_64 rng(1);
  exchange.Exchange(0, views, rng);
  // THEN only the links that are up carried a delta
  EXPECT_EQ(views[0].replica().TotalVisits(s.starts[1]), 1);
  EXPECT_EQ(views[1].replica().TotalVisits(s.starts[0]), 1);
  EXPECT_EQ(views[2].replica().TotalVisits(s.starts[0]), 0);
  EXPECT_EQ(views[0].replica().TotalVisits(s.starts[2]), 0);
}

TEST(Links, ConfigErrorsNameTheField) {
  auto Expect = [](const std::string& set, const std::string& field) {
    proto::Config c;
    ApplyOverride(&c, "env.links.enabled=true");
    ApplyOverride(&c, set);
    try {
      ValidateConfig(c, "test.textproto");
      ADD_FAILURE() << set << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  Expect("env.links.range_cells=0", "env.links.range_cells");
  Expect("env.links.edge_loss=1.5", "env.links.edge_loss");
  Expect("env.links.relay_bytes=-1", "env.links.relay_bytes");
  Expect("env.links.sensitivity_dbm=-10", "env.links.sensitivity_dbm");
  Expect("env.map_delta_delay=2", "env.links.enabled");
}

}  // namespace
}  // namespace uavloc
