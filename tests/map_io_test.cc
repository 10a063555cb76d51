// Map files: the authors' CSV maps, MovingAI .map files, errors and validation.
#include "common/map/map_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <set>
#include <stdexcept>

namespace uavloc {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(MapIo, LoadsThe72PaperMapsSortedAndValid) {
  // GIVEN the authors' training maps
  // WHEN the directory is loaded
  const std::vector<Scenario> maps = LoadMapDir(UAVLOC_PAPER_MAPS_DIR);
  // THEN there are 72 valid scenarios, sorted by file name, on 8 layouts
  ASSERT_EQ(maps.size(), 72u);
  std::set<std::string> layouts;
  for (size_t i = 0; i < maps.size(); ++i) {
    const Scenario& s = maps[i];
    if (i > 0) {
      EXPECT_LT(maps[i - 1].name + ".csv", s.name + ".csv");
    }
    EXPECT_NO_THROW(ValidateScenario(s, s.name));
    EXPECT_GE(s.starts.size(), 1u) << s.name;
    for (int c = 0; c < s.grid.cols(); ++c) {
      EXPECT_TRUE(s.grid.IsObstacle({0, c}) && s.grid.IsObstacle({s.grid.rows() - 1, c})) << s.name;
    }
    layouts.insert(s.layout);
  }
  EXPECT_EQ(layouts, (std::set<std::string>{"20x30", "20x40", "20x50", "21x40", "21x50", "30x30",
                                            "30x60", "32x61"}));
}

TEST(MapIo, CsvCellsTargetAndStartsInRowMajorOrder) {
  // GIVEN train_map1.csv (CRLF): 30x60, '+' at (1,1) and (1,4), '*' at (16,24)
  const Scenario s = LoadMapFile(std::string(UAVLOC_PAPER_MAPS_DIR) + "/train_map1.csv");
  EXPECT_EQ(s.name, "train_map1");
  EXPECT_EQ(s.layout, "30x60");
  EXPECT_EQ(s.grid.rows(), 30);
  EXPECT_EQ(s.grid.cols(), 60);
  EXPECT_EQ(s.target, (Cell{16, 24}));
  EXPECT_EQ(s.starts, (std::vector<Cell>{{1, 1}, {1, 4}}));
  EXPECT_TRUE(s.grid.IsObstacle({3, 8}));  // row 3: 1,0,0,0,0,0,0,0,1,...
  EXPECT_TRUE(s.grid.IsFree({3, 7}));
  EXPECT_TRUE(s.grid.IsFree(s.target));
}

TEST(MapIo, CsvLineEndingsDoNotMatter) {
  const std::string crlf = ReadAll(std::string(UAVLOC_PAPER_MAPS_DIR) + "/train_map31.csv");
  ASSERT_NE(crlf.find("\r\n"), std::string::npos);
  std::string lf;
  for (char c : crlf) {
    if (c != '\r') lf += c;
  }
  const Scenario a = ParseCsvMap(crlf, "crlf", "m");
  const Scenario b = ParseCsvMap(lf + "\n\n", "lf", "m");
  EXPECT_EQ(a.grid.raw(), b.grid.raw());
  EXPECT_EQ(a.target, b.target);
  EXPECT_EQ(a.starts, b.starts);
}

TEST(MapIo, MovingAiMapHasGridButNoPlacement) {
  // GIVEN a MovingAI map with every kind of char
  const std::string text = "type octile\r\nheight 3\nwidth 4\nmap\n.GS@\nTW..\n....\n";
  // WHEN parsed THEN '.', 'G', 'S' are free, others obstacles, and no placement
  const Scenario s = ParseMovingAiMap(text, "m.map", "m");
  EXPECT_FALSE(HasPlacement(s));
  EXPECT_TRUE(s.starts.empty());
  EXPECT_EQ(s.layout, "m");
  const std::vector<std::string> expect = {"...#", "##..", "...."};
  EXPECT_EQ(FormatLayoutRows(s.grid), expect);
}

TEST(MapIo, WritersRoundTrip) {
  const Scenario s = LoadMapFile(std::string(UAVLOC_PAPER_MAPS_DIR) + "/train_map81.csv");
  const Scenario csv = ParseCsvMap(FormatCsvMap(s), "csv", "x");
  EXPECT_EQ(csv.grid.raw(), s.grid.raw());
  EXPECT_EQ(csv.target, s.target);
  EXPECT_EQ(csv.starts, s.starts);
  EXPECT_EQ(ParseMovingAiMap(FormatMovingAiMap(s.grid), "map", "x").grid.raw(), s.grid.raw());
  EXPECT_EQ(ParseLayoutRows(FormatLayoutRows(s.grid), "rows").raw(), s.grid.raw());
}

TEST(MapIo, CsvErrorsNameLineColumnAndExpectation) {
  struct Case {
    std::string text, expect;
  };
  const std::string ok_rows = "1,1,1,1\n1,+,0,1\n1,0,*,1\n1,1,1,1\n";
  const Case cases[] = {
      {"", "t.csv: empty file"},
      {"\r\n\n", "t.csv: empty file"},
      {"1,1,1,1\n1,+,0\n1,0,*,1\n1,1,1,1\n", "t.csv:2:6: expected 4 fields (as line 1), got 3"},
      {"1,1,1,1\n1,+,0,1,1\n1,0,*,1\n", "t.csv:2:9: expected 4 fields (as line 1), got more"},
      {"1,1,1,1\n1,+,x,1\n1,0,*,1\n1,1,1,1\n", "t.csv:2:5: expected one of '0'"},
      {"1,1,1,1\n1,+,00,1\n1,0,*,1\n",
       "t.csv:2:5: expected one of '0' (free), '1' (obstacle), "
       "'*' (target), '+' (start), got '00'"},
      {"1,1,1,1\n1,+,,1\n1,0,*,1\n", "got ''"},
      {"1,1,1,1\n1,+,0.5,1\n1,0,*,1\n", "t.csv:2:7: expected one of '0'"},
      {"1,1,1,1\n1,+,0.0,1\n1,0,*,1\n", "t.csv:2:9: expected 4 fields (as line 1), got more"},
      {"1,1,1,1\n\n1,0,*,1\n1,+,1,1\n", "t.csv:2:1: empty row"},
      {"1,1,1,1\n1,+,0,1\n1,1,1,1\n", "no target '*'"},
      {"1,1,1,1\n1,*,0,1\n1,0,*,1\n1,+,1,1\n",
       "t.csv:3:5: second target '*'; the first is at line 2, column 3"},
      {"1,1,1,1\n1,0,0,1\n1,0,*,1\n1,1,1,1\n", "no drone start '+'"},
      {"1,1,1,1\n1,+,1,1\n1,1,*,1\n1,1,1,1\n", "start 0 (row 1, col 1) cannot reach the target"},
      {"1,1\n+,*\n1,1\n", "t.csv:1:1: row has 2 fields; expected 3..1024"},
      {"+,*,0\n1,1,1\n", "map has 2 rows; expected 3..1024"},
      {"1,1,1,1\n1,+,0,1\n1,0,*,1\n1,1,1,1\xff", "t.csv:4:7: expected one of '0'"},
  };
  EXPECT_NO_THROW(ParseCsvMap(ok_rows, "t.csv", "t"));
  // '.' is a mistyped ',' (the authors' train_map23.csv has one).
  EXPECT_EQ(ParseCsvMap("1,1,1,1\n1,+.0,1\n1,0,*,1\n1,1.1,1\n", "t.csv", "t").grid.raw(),
            ParseCsvMap(ok_rows, "t.csv", "t").grid.raw());
  for (const Case& c : cases) {
    EXPECT_NE(ErrorOf([&] { ParseCsvMap(c.text, "t.csv", "t"); }).find(c.expect), std::string::npos)
        << "input: " << c.text
        << "\nmessage: " << ErrorOf([&] { ParseCsvMap(c.text, "t.csv", "t"); });
  }
  // Absurd sizes are refused before building the grid.
  EXPECT_NE(ErrorOf([] {
              ParseCsvMap(std::string(1025, '\n') + "x", "t.csv", "t");
            }).find("too many rows"),
            std::string::npos);
  std::string wide = "0";
  for (int i = 0; i < 1024; ++i) wide += ",0";
  EXPECT_NE(ErrorOf([&] { ParseCsvMap(wide, "t.csv", "t"); }).find("1025 fields"),
            std::string::npos);
}

TEST(MapIo, MovingAiErrorsNameLineColumnAndExpectation) {
  struct Case {
    std::string text, expect;
  };
  const std::string body = "map\n...\n...\n...\n";
  const Case cases[] = {
      {"", "m.map: empty file"},
      {"type octile\nheight 3\nwidth 3\n", "m.map:4:1: file ends in the header; expected 'map'"},
      {"type grid\nheight 3\nwidth 3\n" + body,
       "m.map:1:6: expected 'octile' after 'type', got 'grid'"},
      {"height 3\nwidth 3\n" + body, "header has no 'type octile' line"},
      {"type octile\nwidth 3\n" + body, "header has no 'height' field"},
      {"type octile\nheight 3\n" + body, "header has no 'width' field"},
      {"type octile\nheight x3\nwidth 3\n" + body,
       "m.map:2:8: expected height an integer in 3..1024, got 'x3'"},
      {"type octile\nheight 99999999999999\nwidth 3\n" + body,
       "m.map:2:8: expected height an integer"},
      {"type octile\nheight 2\nwidth 3\n" + body, "got '2'"},
      {"type octile\nheight 3\nwidth 2000\n" + body, "got '2000'"},
      {"type octile\nheight 3\nheight 3\nwidth 3\n" + body, "m.map:3:1: duplicate 'height'"},
      {"type octile\ncolour red\n" + body, "m.map:2:1: expected a header field"},
      {"type octile\nheight 3\nwidth 3\nmap\n...\n..\n...\n",
       "m.map:6:3: expected 3 chars per row, got 2"},
      {"type octile\nheight 3\nwidth 3\nmap\n...\n....\n...\n",
       "m.map:6:4: expected 3 chars per row, got 4"},
      {"type octile\nheight 3\nwidth 3\nmap\n...\n...\n",
       "m.map:7:1: file ends after 2 map rows; expected 3"},
      {"type octile\nheight 3\nwidth 3\nmap\n...\n. .\n...\n", "m.map:6:2: expected a map char"},
      {"type octile\nheight 3\nwidth 3\nmap\n...\n.\t.\n...\n", "got byte 0x09"},
      {"type octile\nheight 3\nwidth 3\n" + body + "@@@\n",
       "m.map:8:1: expected end of file after 3 map rows"},
  };
  EXPECT_NO_THROW(
      ParseMovingAiMap("type octile\nheight 3\nwidth 3\n" + body + "\n\n", "m.map", "m"));
  for (const Case& c : cases) {
    const std::string msg = ErrorOf([&] { ParseMovingAiMap(c.text, "m.map", "m"); });
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "input: " << c.text << "\nmessage: " << msg;
  }
}

TEST(MapIo, FileAndDirectoryErrors) {
  // GIVEN a scratch directory with a wrong extension, an empty dir and a bad map
  const fs::path dir = fs::path(::testing::TempDir()) / "uavloc_map_io_test";
  fs::remove_all(dir);
  fs::create_directories(dir / "empty");
  std::ofstream(dir / "notes.txt") << "x";
  std::ofstream(dir / "bad.csv") << "1,1,1\n1,+,1\n";
  struct Case {
    std::function<void()> f;
    std::string expect;
  };
  const Case cases[] = {
      {[&] { LoadMapFile((dir / "notes.txt").string()); }, "unknown map file extension '.txt'"},
      {[&] { LoadMapFile((dir / "missing.map").string()); }, "missing.map: cannot open"},
      {[&] { LoadMapFile((dir / "empty").string() + "/x.csv"); }, "cannot open"},
      {[&] { LoadMapDir((dir / "empty").string()); }, "has no .map or .csv files"},
      {[&] { LoadMapDir((dir / "nope").string()); }, "is not a directory"},
      {[&] { LoadMapDir(dir.string()); }, "bad.csv: map has 2 rows"},
  };
  for (const Case& c : cases) {
    const std::string msg = ErrorOf(c.f);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
  }
  fs::remove_all(dir);
}

TEST(MapIo, ValidateScenarioRejectsBadPlacements) {
  // GIVEN a 5x6 room whose right part (col 4) is reachable only by a diagonal squeeze
  Scenario base;
  base.grid = ParseLayoutRows({"######", "#..#.#", "#...##", "#..#.#", "######"}, "rows");
  base.target = {2, 2};
  base.starts = {{1, 1}, {3, 1}};
  ASSERT_NO_THROW(ValidateScenario(base, "s"));
  struct Case {
    Cell target;
    std::vector<Cell> starts;
    std::string expect;
  };
  const Case cases[] = {
      {{9, 2}, {{1, 1}}, "s: target (row 9, col 2) is outside the 5x6 map"},
      {{0, 0}, {{1, 1}}, "target (row 0, col 0) is on an obstacle"},
      {{2, 2}, {}, "no drone start"},
      {{2, 2}, {{1, 1}, {-1, 1}}, "start 1 (row -1, col 1) is outside"},
      {{2, 2}, {{1, 3}}, "start 0 (row 1, col 3) is on an obstacle"},
      {{2, 2}, {{1, 1}, {2, 1}, {1, 1}}, "start 2 (row 1, col 1) is the cell of start 0"},
      {{2, 2}, {{1, 1}, {1, 4}}, "start 1 (row 1, col 4) cannot reach the target"},
      {{3, 4}, {{1, 1}}, "start 0 (row 1, col 1) cannot reach the target (row 3, col 4)"},
  };
  for (const Case& c : cases) {
    Scenario s = base;
    s.target = c.target;
    s.starts = c.starts;
    const std::string msg = ErrorOf([&] { ValidateScenario(s, "s"); });
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
  }
  // A grid whose data does not match its size is refused too.
  Scenario tiny = base;
  tiny.grid = Grid(2, 9);
  EXPECT_NE(ErrorOf([&] { ValidateScenario(tiny, "s"); }).find("map has 2 rows; expected 3..1024"),
            std::string::npos);
}

TEST(MapIo, LayoutRowErrors) {
  EXPECT_NE(ErrorOf([] { ParseLayoutRows({}, "L"); }).find("L: layout has no rows"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ParseLayoutRows({"...", "..", "..."}, "L");
            }).find("L: row 2: has 2 chars"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ParseLayoutRows({"...", ".x.", "..."}, "L");
            }).find("row 2, column 2"),
            std::string::npos);
}

// Truncated and garbled versions of real maps either parse into a valid
// scenario or throw std::invalid_argument: never anything else, never a crash.
TEST(MapIo, GarbledInputNeverCrashes) {
  const std::string csv = ReadAll(std::string(UAVLOC_PAPER_MAPS_DIR) + "/train_map31.csv");
  const std::string map = FormatMovingAiMap(ParseCsvMap(csv, "c", "c").grid);
  std::mt19937_64 rng(7);
  const std::string alphabet = "01*+,\r\n .@GSTmaptypeoctileheightwidth-9\xff";
  int parsed = 0, rejected = 0;
  auto attempt = [&](const std::string& text, bool is_csv) {
    try {
      const Scenario s = is_csv ? ParseCsvMap(text, "f", "f") : ParseMovingAiMap(text, "f", "f");
      if (is_csv) ValidateScenario(s, "f");
      ++parsed;
    } catch (const std::invalid_argument&) {
      ++rejected;
    }
  };
  for (const std::string* src : {&csv, &map}) {
    const bool is_csv = src == &csv;
    for (size_t n = 0; n <= src->size(); n += 23) attempt(src->substr(0, n), is_csv);
    for (int trial = 0; trial < 400; ++trial) {
      std::string t = *src;
      const int edits = 1 + int(rng() % 4);
      for (int k = 0; k < edits && !t.empty(); ++k) {
        const size_t at = rng() % t.size();
        switch (rng() % 4) {
          case 0:
            t[at] = alphabet[rng() % alphabet.size()];
            break;
          case 1:
            t[at] = char(rng() & 0xff);
            break;
          case 2:
            t.erase(at, 1 + rng() % 40);
            break;
          default:
            t.insert(at, t.substr(rng() % t.size(), 1 + rng() % 40));
            break;
        }
      }
      attempt(t, is_csv);
    }
  }
  // THEN both outcomes occurred (the fuzzing reached the parser's both paths)
  EXPECT_GT(parsed, 0);
  EXPECT_GT(rejected, 0);
}

}  // namespace
}  // namespace uavloc
