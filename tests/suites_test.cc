// Suite files, suite lookup and the training scenario sources
// (common/map/suite_io.h, world/suites.h, world/scenario_source.h).
#include "world/suites.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/map/shortest_path.h"
#include "common/sensing/signal.h"
#include "common/map/suite_io.h"
#include "world/scenario_source.h"

namespace uavloc {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("uavloc_suites_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Suites, CheckedInFilesMatchTheGenerator) {
  // GIVEN the two generated suites WHEN regenerating them from their seeds
  for (const SuiteSpec* spec : GeneratedSuiteSpecs()) {
    const std::string text = FormatSuite(GenerateSuitePb(*spec), SuiteHeader(*spec));
    // THEN the checked-in file is byte-identical (run `uavloc gen-suites` if not)
    EXPECT_EQ(ReadAll(fs::path(SuitesDir()) / spec->file), text) << spec->file;
  }
}

TEST(Suites, TestSuitesHave100ValidScenarios) {
  struct Case {
    const char* name;
    int min_side, max_rows, max_cols;
  };
  const proto::SignalConfig signal;
  const proto::DetectionConfig detection;
  BfsScratch scratch;
  for (const Case& c : {Case{"test", 22, 40, 40}, Case{"test-large", 64, 96, 96}}) {
    // GIVEN a test suite loaded by name
    const std::vector<Scenario> suite = LoadSuite(c.name);
    // THEN it holds 10 layouts x 10 placements of the documented sizes
    ASSERT_EQ(suite.size(), 100u) << c.name;
    std::set<std::string> layouts, names;
    for (const Scenario& s : suite) {
      layouts.insert(s.layout);
      names.insert(s.name);
      EXPECT_GE(std::min(s.grid.rows(), s.grid.cols()), c.min_side) << s.name;
      EXPECT_LE(s.grid.rows(), c.max_rows) << s.name;
      EXPECT_LE(s.grid.cols(), c.max_cols) << s.name;
      // AND every placement has 8 silent starts, each of which can reach the target
      ASSERT_EQ(int(s.starts.size()), kSuiteStarts) << s.name;
      const std::vector<int> from_target = BfsDistances(s.grid, s.target);
      for (Cell start : s.starts) {
        EXPECT_GT(Distance(start, s.target), signal.weak_radius()) << s.name;
        EXPECT_GT(from_target[size_t(s.grid.Index(start))], 0) << s.name;
      }
      EXPECT_GT(OracleSteps(s, kSuiteStarts, detection, &scratch), 0) << s.name;
    }
    EXPECT_EQ(layouts.size(), 10u);
    EXPECT_EQ(names.size(), 100u);
  }
}

TEST(Suites, NamesAliasesAndListsResolve) {
  // GIVEN the same suite named two ways THEN the same scenarios come back
  const std::vector<Scenario> a = LoadSuite("test-large"), b = LoadSuite("test_large");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a[17].name, b[17].name);
  // AND a comma-separated list of map files concatenates them in order
  const std::string dir = SuitesDir() + "/paper_train/";
  const std::vector<Scenario> two = LoadSuite(dir + "train_map5.csv," + dir + "train_map31.csv");
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].name, "train_map5");
  EXPECT_EQ(two[1].name, "train_map31");
  EXPECT_EQ(LoadSuite(proto::TEST).size(), 100u);
  EXPECT_THROW(LoadSuite(proto::TRAIN), std::invalid_argument);
  // AND every enum's name is the one --maps takes: each fixed suite loads by
  // it as by the enum
  EXPECT_EQ(SuiteName(proto::TEST_LARGE), "test-large");
  EXPECT_EQ(SuiteName(proto::PAPER_TRAIN), "paper-train");
  EXPECT_EQ(SuiteName(proto::TRAIN), "train");
  for (proto::MapSuite s : {proto::TEST_RADIO, proto::TEST_MULTI, proto::TEST_MOVING, proto::VAL})
    EXPECT_EQ(LoadSuite(s)[3].name, LoadSuite(SuiteName(s))[3].name) << SuiteName(s);
}

TEST(Suites, PaperTrainHasTheAuthors72MapsInNaturalOrder) {
  const std::vector<Scenario> maps = LoadSuite("paper-train");
  ASSERT_EQ(maps.size(), 72u);
  EXPECT_EQ(maps[0].name, "train_map1");
  EXPECT_EQ(maps[1].name, "train_map2");
  EXPECT_EQ(maps[9].name, "train_map10");
  EXPECT_EQ(maps.back().name, "train_map81");
  std::set<std::string> layouts;
  for (const Scenario& s : maps) {
    layouts.insert(s.layout);
    EXPECT_GE(s.starts.size(), 1u) << s.name;
  }
  EXPECT_EQ(layouts.size(), 8u);  // the authors' 8 sizes
}

TEST(Suites, BareMapGetsSeededPlacements) {
  // GIVEN a MovingAI map without target or starts
  const fs::path dir = TempDir("bare");
  {
    std::ofstream out(dir / "hall.map");
    out << "type octile\nheight 12\nwidth 20\nmap\n";
    for (int r = 0; r < 12; ++r) {
      for (int c = 0; c < 20; ++c) out << ((r == 0 || c == 0 || r == 11 || c == 19) ? '@' : '.');
      out << "\n";
    }
  }
  SuiteOptions o;
  o.placements = 5;
  o.drones = 3;
  // WHEN loading it (by directory) twice
  const std::vector<Scenario> a = LoadSuite(dir.string(), o), b = LoadSuite(dir.string(), o);
  // THEN it yields 5 named, deterministic, valid placements
  ASSERT_EQ(a.size(), 5u);
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].name, "hall_p" + std::to_string(k));
    EXPECT_EQ(a[k].layout, "hall");
    EXPECT_EQ(a[k].target, b[k].target);
    EXPECT_EQ(a[k].starts, b[k].starts);
    ASSERT_EQ(a[k].starts.size(), 3u);
    for (Cell c : a[k].starts) EXPECT_GT(Distance(c, a[k].target), 6.0);
  }
  // AND another seed gives other placements
  o.seed = 2;
  EXPECT_NE(LoadSuite(dir.string(), o)[0].target, a[0].target);
  fs::remove_all(dir);
}

TEST(Suites, MinStartsExtendsMapsWithFewStarts) {
  SuiteOptions o;
  o.min_starts = 4;
  const std::string path = SuitesDir() + "/paper_train/train_map1.csv";
  const Scenario plain = LoadSuite(path)[0];
  const Scenario more = LoadSuite(path, o)[0];
  ASSERT_EQ(plain.starts.size(), 2u);
  ASSERT_EQ(more.starts.size(), 4u);
  EXPECT_EQ(more.starts[0], plain.starts[0]);  // the CSV's own starts come first
  EXPECT_EQ(more.starts[1], plain.starts[1]);
}

TEST(Suites, UnknownNamesAndDirsErrorClearly) {
  try {
    LoadSuite("no-such-suite");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'no-such-suite'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("test-large, test-radio, test-multi, test-moving, val, val-wide, val-large, val-radio, val-multi, val-moving, paper-train"), std::string::npos);
  }
  const fs::path empty = TempDir("empty");
  EXPECT_THROW(LoadSuite(empty.string()), std::invalid_argument);
  EXPECT_THROW(LoadSuite("test,"), std::invalid_argument);
  fs::remove_all(empty);
}

TEST(Suites, SuitesDirHonoursTheEnvironment) {
  const fs::path dir = TempDir("env");
  ASSERT_EQ(setenv("UAVLOC_SUITES_DIR", dir.c_str(), 1), 0);
  EXPECT_EQ(SuitesDir(), dir.string());
  EXPECT_THROW(LoadSuite("test"), std::invalid_argument);  // no test.textproto there
  ASSERT_EQ(setenv("UAVLOC_SUITES_DIR", (dir / "missing").c_str(), 1), 0);
  EXPECT_THROW(SuitesDir(), std::invalid_argument);
  unsetenv("UAVLOC_SUITES_DIR");
  EXPECT_TRUE(fs::exists(fs::path(SuitesDir()) / "test.textproto"));
  fs::remove_all(dir);
}

// ------------------------------------------------------------ suite files

// A 4x5 layout 'a' with inner obstacles at (1, 0) and (1, 2); line numbers below refer to it.
const char* kLayout =
    "layout {\n"          // line 1
    "  name: \"a\"\n"     // 2
    "  rows: 4\n"         // 3
    "  cols: 5\n"         // 4
    "  row: \"#####\"\n"  // 5
    "  row: \"#.#..\"\n"  // 6
    "  row: \".....\"\n"  // 7
    "  row: \".....\"\n"  // 8
    "}\n";                // 9

TEST(SuiteIo, BadFilesNameFileLineColumnAndField) {
  struct Case {
    std::string text;
    std::string expected;  // substring of the error
  };
  const std::string layout = kLayout;
  const std::string ok_place =
      "placement { layout: \"a\" target { row: 3 col: 4 } start { row: 3 col: 0 } }\n";
  const std::vector<Case> cases = {
      {"layout { name: \"a\" ", "bad.textproto:1:"},
      {"bogus: 1\n",
       "bad.textproto:1:6: Message type \"uavloc.proto.SuitePb\" has no field named \"bogus\""},
      {layout + "wat: 2\n", "bad.textproto:10:4: "},
      {"", "bad.textproto: no layout"},
      {layout, "bad.textproto: no placement"},
      {std::string(kLayout).replace(layout.find("\"#.#..\""), 7, "\"#.#.\""),
       "bad.textproto:6:3: layout 'a' row 2 has 4 chars; cols says 5"},
      {std::string(kLayout).replace(layout.find("\"#.#..\""), 7, "\"#.x..\""),
       "bad.textproto:6:11: layout 'a' row 2 column 3: got 'x'"},
      {std::string(kLayout).replace(layout.find("rows: 4"), 7, "rows: 3") + ok_place,
       "bad.textproto:1:1: layout 'a' has 4 row strings; rows says 3"},
      {layout + layout, "bad.textproto:10:1: layout 'a': name already used by layout 0"},
      {layout + "placement { layout: \"zz\" }\n",
       "bad.textproto:10:1: placement 0: unknown layout 'zz'; expected one of 'a'"},
      {layout + "placement { layout: \"a\" start { row: 3 col: 0 } }\n",
       "placement 0: missing target"},
      {layout + "placement { layout: \"a\" target { row: 3 col: 4 } }\n", "placement 0: no start"},
      {layout + ok_place +
           "placement { layout: \"a\" target { row: 3 col: 4 }\n"
           "  start { row: 3 col: 0 }\n  start { row: 1 col: 2 } }\n",
       "bad.textproto:13:3: placement 1 start 1 (row 1, col 2) is on an obstacle of layout 'a'"},
      {layout + "placement { layout: \"a\" target { row: 9 col: 4 } start { row: 3 col: 0 } }\n",
       "bad.textproto:10:25: placement 0 target (row 9, col 4) is outside layout 'a' (4x5"},
      {layout + "placement { layout: \"a\" target { col: 4 } start { row: 3 col: 0 } }\n",
       "placement 0 target: missing row"},
      {layout + "placement { layout: \"a\" target { row: 3 col: 4 } start { row: 3 col: 0 } "
                "start { row: 3 col: 0 } }\n",
       "bad.textproto:10:1: placement 0 (layout 'a'): start 1 (row 3, col 0) is the cell of start "
       "0"},
      {layout + "placement { layout: \"a\" target { row: 1 col: 3 } start { row: 3 col: 0 } }\n",
       ""},  // reachable: (1,3) connects to row 2 — a valid file
  };
  for (const Case& c : cases) {
    if (c.expected.empty()) {
      EXPECT_NO_THROW(ParseSuite(c.text, "bad.textproto")) << c.text;
      continue;
    }
    try {
      ParseSuite(c.text, "bad.textproto");
      ADD_FAILURE() << "no error for:\n" << c.text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos)
          << "got: " << e.what() << "\nexpected: " << c.expected;
    }
  }
}

TEST(SuiteIo, UnreachableTargetIsRejected) {
  // GIVEN a wall that closes the target off THEN ValidateScenario's reachability check fires
  const std::string text =
      "layout { name: \"w\" rows: 3 cols: 5 row: \"..#..\" row: \"..#..\" row: \"..#..\" }\n"
      "placement { layout: \"w\" target { row: 1 col: 4 } start { row: 1 col: 0 } }\n";
  try {
    ParseSuite(text, "w.textproto");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("w.textproto:2:1: placement 0 (layout 'w')"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot reach the target"), std::string::npos);
  }
}

TEST(SuiteIo, FormatAndParseRoundTrip) {
  // GIVEN generated scenarios WHEN written and read back
  const std::vector<Scenario> original = GenerateSuite(TestSuiteSpec());
  const fs::path dir = TempDir("roundtrip");
  const std::string path = (dir / "rt.textproto").string();
  SaveSuiteFile(path, MakeSuitePb("rt", 7, original), "a header\nsecond line");
  const std::vector<Scenario> back = LoadSuiteFile(path);
  // THEN every scenario comes back identical, names included
  ASSERT_EQ(back.size(), original.size());
  for (size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].name, original[i].name);
    EXPECT_EQ(back[i].layout, original[i].layout);
    EXPECT_EQ(back[i].grid.raw(), original[i].grid.raw());
    EXPECT_EQ(back[i].target, original[i].target);
    EXPECT_EQ(back[i].starts, original[i].starts);
  }
  EXPECT_EQ(ReadAll(path).rfind("# a header\n# second line\n", 0), 0u);
  // AND a layout name reused with another grid is refused
  std::vector<Scenario> clash = {original[0], original[10]};
  clash[1].layout = clash[0].layout;
  EXPECT_THROW(MakeSuitePb("x", 0, clash), std::invalid_argument);
  fs::remove_all(dir);
}

// ------------------------------------------------------------ training sources

TEST(TrainSource, GeneratedScenariosAreValidAndReproducible) {
  proto::EnvConfig env;
  env.set_train_layout_pool(8);
  auto a = MakeTrainSource(env, 5), b = MakeTrainSource(env, 5);
  std::mt19937_64 ra(1), rb(1);
  for (int episode = 0; episode < 20; ++episode) {
    // GIVEN two sources with the same seeds WHEN drawing episodes
    const Scenario& x = a->Next(episode % 3, 4, ra);
    const Scenario& y = b->Next(episode % 3, 4, rb);
    // THEN they agree, and each scenario is a valid 4-drone placement of the pool
    EXPECT_EQ(x.layout, y.layout);
    EXPECT_EQ(x.target, y.target);
    EXPECT_EQ(x.starts, y.starts);
    ASSERT_EQ(x.starts.size(), 4u);
    EXPECT_EQ(x.layout.rfind("train_L", 0), 0u);
    EXPECT_GE(x.grid.rows(), env.train_min_rows());
    EXPECT_LE(x.grid.cols(), env.train_max_cols());
    for (Cell c : x.starts) EXPECT_GT(Distance(c, x.target), 6.0);
    EXPECT_GT(OracleSteps(x, 4, env.detection()), 0);
  }
  // AND a reference stays valid while other envs draw
  const Scenario& env0 = a->Next(0, 2, ra);
  const Cell target = env0.target;
  a->Next(1, 2, ra);
  a->Next(7, 2, ra);
  EXPECT_EQ(env0.target, target);
}

TEST(TrainSource, PaperMapsSwitchEveryNResetsPerEnv) {
  proto::EnvConfig env;
  env.set_train_suite(proto::PAPER_TRAIN);
  env.set_paper_switch_every(3);
  auto source = MakeTrainSource(env, 1);
  std::mt19937_64 rng(1);
  std::vector<std::string> env0, env1;
  for (int i = 0; i < 6; ++i) env0.push_back(source->Next(0, 2, rng).name);
  for (int i = 0; i < 3; ++i) env1.push_back(source->Next(1, 2, rng).name);
  // THEN env 0 stays on map 1 for 3 resets, then map 2; env 1 starts one map later
  EXPECT_EQ(env0, (std::vector<std::string>{"train_map1", "train_map1", "train_map1", "train_map2",
                                            "train_map2", "train_map2"}));
  EXPECT_EQ(env1[0], "train_map2");
  // AND a swarm larger than the CSV's two starts keeps those and adds more nearby
  const Scenario& csv = source->Next(2, 2, rng);
  const std::vector<Cell> own = csv.starts;
  const Scenario& big = source->Next(2, 5, rng);
  ASSERT_EQ(big.starts.size(), 5u);
  EXPECT_EQ(big.name, csv.name);
  EXPECT_EQ(big.starts[0], own[0]);
  EXPECT_EQ(big.starts[1], own[1]);
}

TEST(TrainSource, RejectsEvaluationSuites) {
  proto::EnvConfig env;
  env.set_train_suite(proto::TEST);
  EXPECT_THROW(MakeTrainSource(env, 1), std::invalid_argument);
}

}  // namespace
}  // namespace uavloc
