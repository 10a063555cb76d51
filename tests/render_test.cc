// Pictures (common/report/render.h): PNG structure, SVG content, raster primitives,
// replica states from paths and the line chart.
#include "common/report/render.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/map/map_io.h"
#include "common/map/map_replica.h"
#include "world/world.h"

namespace uavloc {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("uavloc_render_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

uint32_t BigEndian32(const std::string& s, size_t at) {
  return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 |
         uint32_t(uint8_t(s[at + 2])) << 8 | uint32_t(uint8_t(s[at + 3]));
}

Scenario Room() {
  Scenario s;
  s.name = "room";
  s.layout = "room";
  s.grid = ParseLayoutRows({"..........", "....#.....", "....#.....", "....#.....", ".........."},
                           "room");
  s.target = {2, 8};
  s.starts = {{2, 1}, {4, 0}};
  return s;
}

bool SameRgb(Rgb a, Rgb b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

// GIVEN an episode drawing WHEN written as .png THEN the file has the PNG
// signature and an IHDR chunk of the expected size (cells x px + margins).
TEST(Render, PngHasSignatureAndIhdrSize) {
  const Scenario s = Room();
  EpisodeDrawing d;
  d.scenario = &s;
  d.paths = {{{2, 1}, {1, 2}, {0, 3}, {0, 4}, {0, 5}, {1, 6}}, {{4, 0}, {4, 1}}};
  d.cell_px = 10;
  const std::string path = TempPath("ep.png");
  RenderEpisode(path, d);
  const std::string png = ReadAll(path);
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(BigEndian32(png, 16), uint32_t(10 * 10 + 2 * 10));  // width
  EXPECT_EQ(BigEndian32(png, 20), uint32_t(5 * 10 + 2 * 10));   // height
  std::filesystem::remove(path);
}

// GIVEN the same drawing WHEN rendered in memory THEN cells carry their state
// colour, the target centre is red and a path segment has its drone colour.
TEST(Render, RasterShowsStatesPathsAndTarget) {
  const Scenario s = Room();
  EpisodeDrawing d;
  d.scenario = &s;
  d.paths = {{{0, 0}, {0, 1}, {0, 2}, {0, 1}}};
  d.radii = {};
  d.cell_px = 20;
  const Image img = RenderEpisodeImage(d);
  auto corner = [&](Cell c) { return img.At(20 + c.col * 20 + 2, 20 + c.row * 20 + 2); };
  EXPECT_TRUE(SameRgb(corner({4, 9}), StateColour(kUnknown)));
  EXPECT_TRUE(SameRgb(corner({0, 2}), StateColour(kVisited1)));
  EXPECT_TRUE(SameRgb(corner({0, 1}), StateColour(kVisited2)));
  EXPECT_TRUE(SameRgb(corner({1, 4}), HiddenWallColour()));  // obstacle never sensed
  EXPECT_TRUE(SameRgb(corner({1, 0}), StateColour(kUnknown)));
  const Rgb mid = img.At(20 + 20 + 10, 20 + 10);  // centre of cell (0, 1) on the path
  EXPECT_TRUE(SameRgb(mid, DroneColour(0)));
  const Rgb star = img.At(20 + 8 * 20 + 10, 20 + 2 * 20 + 10);
  EXPECT_GT(star.r, 180);
  EXPECT_LT(star.g, 60);
}

// GIVEN a received-strength field of a world with the radio model and two
// targets WHEN rendered THEN free cells take the field's colour (stronger
// nearer a target, weaker behind the wall), walls stay black and each target
// gets its star.
TEST(Render, FieldColoursFreeCellsAndEveryTargetHasAStar) {
  Scenario s = Room();
  s.extra_targets = {{4, 1}};
  proto::EnvConfig env;
  env.set_targets(2);
  env.mutable_radio()->set_enabled(true);
  env.mutable_radio()->set_shadowing_std_db(0);
  World w(env);
  w.Reset(s, 1, 0);
  EpisodeDrawing d;
  d.scenario = &s;
  d.targets = w.target_cells();
  d.radii = {};
  d.cell_px = 20;
  for (int i = 0; i < s.grid.size(); ++i) d.field.push_back(w.MeanSignalAt(s.grid.CellAt(i)));
  // Target (2, 8) alone: the wall at col 4 costs wall_loss_db beyond the distance.
  proto::EnvConfig one = env;
  one.set_targets(1);
  World alone(one);
  alone.Reset(s, 1, 0);
  const proto::RadioConfig& radio = env.radio();
  const double per_unit = radio.sensitivity_dbm() - radio.tx_power_dbm() + radio.path_loss_1m_db();
  const double wall_drop = radio.wall_loss_db() / -per_unit;  // one wall, normalised
  const double free_drop = 10 * radio.path_loss_exponent() * std::log10(5.0 / 3.0) / -per_unit;
  EXPECT_NEAR(alone.MeanSignalAt({2, 5}) - alone.MeanSignalAt({2, 3}), wall_drop + free_drop,
              0.02);  // whole-dB reports
  const Image img = RenderEpisodeImage(d);
  auto corner = [&](Cell c) { return img.At(20 + c.col * 20 + 2, 20 + c.row * 20 + 2); };
  EXPECT_TRUE(SameRgb(corner({0, 0}), FieldColour(d.field[0])));
  EXPECT_TRUE(SameRgb(corner({1, 4}), StateColour(kObstacle)));
  for (Cell t : d.targets) {
    const Rgb star = img.At(20 + t.col * 20 + 10, 20 + t.row * 20 + 10);
    EXPECT_GT(star.r, 180) << t.row << "," << t.col;
    EXPECT_LT(star.g, 60) << t.row << "," << t.col;
  }
  EXPECT_NE(RenderEpisodeSvg(d).find("received strength"), std::string::npos);
}

// GIVEN paths WHEN replica states are derived THEN visits count per cell (1, 2,
// >= 3 -> states 2, 3, 4) and obstacles next to path cells are known.
TEST(Render, StatesFromPathsCountVisitsAndSensedObstacles) {
  const Scenario s = Room();
  const auto st = StatesFromPaths(s.grid, {{{1, 3}, {2, 3}, {1, 3}}, {{1, 3}, {0, 0}}});
  EXPECT_EQ(st[s.grid.Index({1, 3})], kVisited3);
  EXPECT_EQ(st[s.grid.Index({2, 3})], kVisited1);
  EXPECT_EQ(st[s.grid.Index({1, 4})], kObstacle);
  EXPECT_EQ(st[s.grid.Index({3, 4})], kObstacle);  // diagonal neighbour of (2, 3)
  EXPECT_EQ(st[s.grid.Index({4, 9})], kUnknown);
}

// GIVEN a drawing WHEN written as .svg THEN it is one svg element with the grid,
// a polyline per path, the target polygon and a legend; other extensions throw.
TEST(Render, SvgHasGridPathsAndLegend) {
  const Scenario s = Room();
  EpisodeDrawing d;
  d.scenario = &s;
  d.paths = {{{2, 1}, {2, 2}}, {{4, 0}, {3, 1}}};
  d.title = "room <test>";
  const std::string path = TempPath("ep.svg");
  RenderEpisode(path, d);
  const std::string svg = ReadAll(path);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  size_t polylines = 0;
  for (size_t at = svg.find("<polyline"); at != std::string::npos;
       at = svg.find("<polyline", at + 1)) {
    ++polylines;
  }
  EXPECT_EQ(polylines, 2u);
  EXPECT_NE(svg.find("<polygon"), std::string::npos);
  EXPECT_NE(svg.find("visited 3+"), std::string::npos);
  EXPECT_NE(svg.find("room &lt;test&gt;"), std::string::npos);
  std::filesystem::remove(path);
  EXPECT_THROW(RenderEpisode(TempPath("ep.bmp"), d), std::invalid_argument);
  EpisodeDrawing empty;
  EXPECT_THROW(RenderEpisodeSvg(empty), std::invalid_argument);
}

TEST(Render, LinksUpAreDrawnBetweenTheDronesLastCells) {
  // GIVEN three drones where 1 heard 0 and nobody heard 2 (env.links masks)
  EXPECT_EQ(LinkPairs({0b000u, 0b001u, 0b000u}), (std::vector<std::pair<int, int>>{{0, 1}}));
  EXPECT_EQ(LinkPairs({0b110u, 0b001u, 0b001u}),
            (std::vector<std::pair<int, int>>{{0, 1}, {0, 2}}));
  const Scenario s = Room();
  EpisodeDrawing d;
  d.scenario = &s;
  d.paths = {{{2, 1}, {2, 2}}, {{4, 0}, {4, 6}}};
  const Rgb before = RenderEpisodeImage(d).At(0, 0);
  // WHEN the drawing names the link 0-1
  d.links = {{0, 1}};
  // THEN the SVG has one dashed line and the raster differs from the one without
  const std::string svg = RenderEpisodeSvg(d);
  EXPECT_NE(svg.find("<line"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray=\"4 2\""), std::string::npos);
  const Image with = RenderEpisodeImage(d);
  d.links.clear();
  const Image without = RenderEpisodeImage(d);
  bool differs = false;
  for (int y = 0; y < with.height() && !differs; ++y)
    for (int x = 0; x < with.width() && !differs; ++x)
      differs = !SameRgb(with.At(x, y), without.At(x, y));
  EXPECT_TRUE(differs);
  EXPECT_TRUE(SameRgb(before, without.At(0, 0)));
  // AND a link naming a drone without a path is refused
  d.links = {{0, 5}};
  EXPECT_THROW(RenderEpisodeSvg(d), std::invalid_argument);
}

// GIVEN two series WHEN charted THEN the SVG names both with one polyline each;
// mismatched lengths and all-NaN input throw.
TEST(Render, LineChartSvg) {
  const std::vector<ChartSeries> series = {{"success", {0, 1e5, 2e5}, {0.1, 0.5, 0.9}},
                                           {"steps", {0, 1e5, 2e5}, {0.9, NAN, 0.3}}};
  const std::string path = TempPath("chart.svg");
  WriteLineChartSvg(path, "learning curve", "env steps", series, "rate");
  const std::string svg = ReadAll(path);
  EXPECT_NE(svg.find("learning curve"), std::string::npos);
  EXPECT_NE(svg.find(">success<"), std::string::npos);
  EXPECT_NE(svg.find(">steps<"), std::string::npos);
  EXPECT_NE(svg.find("env steps"), std::string::npos);
  std::filesystem::remove(path);
  EXPECT_THROW(LineChartSvg("t", "x", {{"bad", {1, 2}, {1}}}), std::invalid_argument);
  EXPECT_THROW(LineChartSvg("t", "x", {{"nan", {NAN}, {NAN}}}), std::invalid_argument);
}

}  // namespace
}  // namespace uavloc
