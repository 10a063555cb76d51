// The radio model (common/sensing/radio.h): walls crossed, path loss, shadowing fixed
// per cell, sensitivity, whole-dBm reports, and the world's readings with it.
#include "common/sensing/radio.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/map/map_io.h"
#include "world/world.h"

namespace uavloc {
namespace {

// 7 x 9; walls: column 4 rows 0-4 ('#'), one cell at (6, 1).
Grid Walls() {
  return ParseLayoutRows({"....#....",
                          "....#....",
                          "....#....",
                          "....#....",
                          "....#....",
                          ".........",
                          ".#......."},
                         "walls");
}

TEST(Radio, WallsBetweenCountsObstacleCellsTheLineEnters) {
  const Grid g = Walls();
  EXPECT_EQ(WallsBetween(g, {2, 0}, {2, 8}), 1);  // straight through the wall
  EXPECT_EQ(WallsBetween(g, {0, 0}, {4, 8}), 1);  // diagonal-ish through it
  EXPECT_EQ(WallsBetween(g, {5, 0}, {5, 8}), 0);  // below the wall
  EXPECT_EQ(WallsBetween(g, {2, 0}, {2, 3}), 0);  // stops short
  EXPECT_EQ(WallsBetween(g, {2, 4}, {2, 8}), 0);  // the end cells themselves do not count
  // Exactly through a corner is not entering: (6, 0) -> (5, 1) touches the
  // corner of the wall (6, 1) and does not enter it; (6, 0) -> (6, 2) does.
  EXPECT_EQ(WallsBetween(g, {6, 0}, {5, 1}), 0);
  EXPECT_EQ(WallsBetween(g, {6, 0}, {6, 2}), 1);
  // Symmetric.
  for (const auto& [a, b] : std::vector<std::pair<Cell, Cell>>{{{0, 0}, {4, 8}}, {{6, 0}, {0, 7}}})
    EXPECT_EQ(WallsBetween(g, a, b), WallsBetween(g, b, a));
}

proto::RadioConfig Exact() {  // no shadowing, no noise, exact dBm
  proto::RadioConfig r;
  r.set_enabled(true);
  r.set_shadowing_std_db(0);
  r.set_noise_std_db(0);
  r.set_quantum_db(0);
  return r;
}

TEST(Radio, PathLossAndWallLossInDb) {
  const Grid g = Walls();
  const RadioModel m(Exact());
  // 1 m: tx 0 - 40 dB; 10 m: another 10 n log10(10) = 30 dB.
  EXPECT_NEAR(m.MeanRssi(g, {5, 0}, {5, 1}, 0), -40.0, 1e-9);
  EXPECT_NEAR(m.MeanRssi(g, {5, 0}, {5, 0}, 0), -40.0, 1e-9);  // closer than 1 m reads as 1 m
  const double free8 = m.MeanRssi(g, {5, 0}, {5, 8}, 0);
  EXPECT_NEAR(free8, -40.0 - 30.0 * std::log10(8.0), 1e-9);
  // Through one wall: the same distance, 6.9 dB less.
  EXPECT_NEAR(m.MeanRssi(g, {2, 0}, {2, 8}, 0), free8 - 6.9, 1e-5);
  // Normalised: 1 at the 1 m level, 0 at or below the sensitivity.
  EXPECT_FLOAT_EQ(m.Normalise(-40.0), 1.f);
  EXPECT_FLOAT_EQ(m.Normalise(-65.0), 0.5f);
  EXPECT_FLOAT_EQ(m.Normalise(-90.0), 0.f);
  EXPECT_FLOAT_EQ(m.Normalise(-120.0), 0.f);
  EXPECT_NEAR(m.Denormalise(0.5f), -65.0, 1e-5);
}

TEST(Radio, ShadowingIsFixedPerCellAndHasItsSpread) {
  std::vector<double> v;
  for (int i = 0; i < 20000; ++i) v.push_back(Shadowing(7, i, 4.0));
  for (int i = 0; i < 100; ++i) EXPECT_EQ(Shadowing(7, i, 4.0), v[size_t(i)]);  // same cell, same value
  EXPECT_NE(Shadowing(8, 0, 4.0), v[0]);                                   // another scenario
  double mean = 0, var = 0;
  for (double x : v) mean += x / double(v.size());
  for (double x : v) var += (x - mean) * (x - mean) / double(v.size());
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(std::sqrt(var), 4.0, 0.1);
  EXPECT_EQ(Shadowing(7, 3, 0.0), 0.0);
}

TEST(Radio, ReportsAreWholeDbmWithNoisePerReading) {
  const Grid g = Walls();
  proto::RadioConfig cfg = Exact();
  cfg.set_quantum_db(1);
  cfg.set_noise_std_db(2);
  const RadioModel m(cfg);
  std::mt19937_64 rng(3);
  std::vector<double> got;
  for (int k = 0; k < 200; ++k) got.push_back(m.ReportedRssi(g, {5, 0}, {5, 8}, 0, &rng));
  for (double x : got) EXPECT_EQ(x, std::round(x));
  EXPECT_GT(*std::max_element(got.begin(), got.end()), *std::min_element(got.begin(), got.end()));
  // Without a noise source the report is the rounded mean.
  EXPECT_EQ(m.ReportedRssi(g, {5, 0}, {5, 8}, 0, nullptr),
            std::round(m.MeanRssi(g, {5, 0}, {5, 8}, 0)));
}

TEST(Radio, WorldReadsTheRadioWhenEnabled) {
  Scenario s;
  s.name = "walls";
  s.grid = Walls();
  s.target = {2, 8};
  s.starts = {{2, 0}, {6, 8}};
  proto::EnvConfig env;
  *env.mutable_radio() = Exact();
  World w(env);
  w.Reset(s, 2, 0);
  const RadioModel m(env.radio());
  for (int d = 0; d < 2; ++d)
    EXPECT_FLOAT_EQ(w.readings()[size_t(d)].signal,
                    m.Normalise(m.MeanRssi(s.grid, s.starts[size_t(d)], s.target, 0)));
  // 8 cells away behind a wall the radio still hears the beacon (-74 dBm);
  // DESIGN's ideal signal is 0 beyond 6 cells.
  EXPECT_GT(w.readings()[0].signal, 0.f);
  World ideal{proto::EnvConfig()};
  ideal.Reset(s, 2, 0);
  EXPECT_EQ(ideal.readings()[0].signal, 0.f);
}

}  // namespace
}  // namespace uavloc
