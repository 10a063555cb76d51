// `uavloc eval` and `uavloc render` end to end: runs the built binary (next to
// the test binary's directory: build/uavloc for build/tests/uavloc_tests) and
// checks its output and exit codes. Skipped when the binary is not built.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace uavloc {
namespace {

std::string Binary() {
  const auto self = std::filesystem::read_symlink("/proc/self/exe");
  return (self.parent_path().parent_path() / "uavloc").string();
}

struct CmdResult {
  int code = -1;
  std::string out;  // stdout and stderr
};

CmdResult Uavloc(const std::string& args) {
  CmdResult r;
  const std::string cmd = Binary() + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

#define SKIP_WITHOUT_BINARY() \
  if (!std::filesystem::exists(Binary())) GTEST_SKIP() << Binary() << " not built"

// GIVEN the test suite WHEN `eval --json` runs the belief baseline on 3
// scenarios THEN it exits 0 and prints one JSON object with the fixed keys.
TEST(CliEval, JsonHasTheFixedKeys) {
  SKIP_WITHOUT_BINARY();
  const CmdResult r = Uavloc("eval --policy belief --maps test --limit 3 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.front(), '{') << r.out;
  for (const char* key :
       {"\"episodes\":3", "\"successes\":", "\"success_rate\":", "\"avg_steps\":",
        "\"wilson_low\":", "\"wilson_high\":", "\"steps_over_oracle\":", "\"crashes_per_episode\":",
        "\"redundancy\":", "\"per_layout\":", "\"policy\":\"belief\"", "\"drones\":1"}) {
    EXPECT_NE(r.out.find(key), std::string::npos) << key << " in " << r.out;
  }
}

// GIVEN the table output WHEN two drones run the oracle THEN the table names
// the policy, the drone count and a per-layout breakdown.
TEST(CliEval, TablePrintsPolicyAndLayouts) {
  SKIP_WITHOUT_BINARY();
  const CmdResult r = Uavloc("eval --policy oracle --maps test --limit 2 --drones 2");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("oracle"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("per layout"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wilson 95%"), std::string::npos) << r.out;
}

// GIVEN two policies WHEN one eval compares them THEN the table has a row for
// each, in order, and the JSON form prints one object per policy per line.
TEST(CliEval, SeveralPoliciesShareOneTable) {
  SKIP_WITHOUT_BINARY();
  const CmdResult r = Uavloc("eval --policy oracle belief --maps test --limit 2");
  ASSERT_EQ(r.code, 0) << r.out;
  const size_t oracle_row = r.out.find("\noracle "), belief_row = r.out.find("\nbelief ");
  ASSERT_NE(oracle_row, std::string::npos) << r.out;
  ASSERT_NE(belief_row, std::string::npos) << r.out;
  EXPECT_LT(oracle_row, belief_row) << r.out;
  EXPECT_NE(r.out.find("per layout (belief)"), std::string::npos) << r.out;
  const CmdResult j = Uavloc("eval --policy oracle belief --maps test --limit 2 --json");
  ASSERT_EQ(j.code, 0) << j.out;
  EXPECT_EQ(std::count(j.out.begin(), j.out.end(), '\n'), 2) << j.out;
  EXPECT_NE(j.out.find("}\n{\"policy\":\"belief\""), std::string::npos) << j.out;
}

// GIVEN bad arguments WHEN eval or render runs THEN it exits non-zero with
// one message naming the flag (and the allowed values).
TEST(CliEval, BadArgumentsNameTheFlag) {
  SKIP_WITHOUT_BINARY();
  struct {
    const char* args;
    const char* expect;
  } cases[] = {
      {"eval --policy nope --maps test", "random, frontier, belief, oracle"},
      {"eval --policy belief --maps no_such_suite", "--maps"},
      {"eval --policy belief --maps test --drones 0", "--drones"},
      {"eval --maps test", "--policy"},
      {"eval --policy oracle belief --maps test --render-dir x", "exactly one --policy"},
      {"render --maps test --scenario 100000 --out x.png", "--scenario"},
      {"render --maps test --out x.gif", "--out"},
  };
  for (const auto& c : cases) {
    const CmdResult r = Uavloc(c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << " -> " << r.out;
  }
}

// GIVEN a scenario WHEN `render` writes a PNG and an SVG THEN both files exist.
TEST(CliEval, RenderWritesPictures) {
  SKIP_WITHOUT_BINARY();
  const auto dir =
      std::filesystem::temp_directory_path() / ("uavloc_cli_render_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const char* name : {"a.png", "a.svg"}) {
    const std::string out = (dir / name).string();
    const CmdResult r = Uavloc("render --maps test --scenario 0 --policy frontier --out " + out);
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_GT(std::filesystem::file_size(out), 100u) << name;
  }
  std::filesystem::remove_all(dir);
}

// GIVEN an 8-drone start where drone 1 is boxed in (every move blocked at
// step 1: test_large_L3_p5, docs/swarm-imitation.md) WHEN `render` draws it
// THEN its line names the crashed drone and step; a clean episode names none.
TEST(CliEval, RenderNamesCrashedDrones) {
  SKIP_WITHOUT_BINARY();
  const std::string out =
      (std::filesystem::temp_directory_path() / ("uavloc_cli_crash_" + std::to_string(::getpid()) + ".svg"))
          .string();
  const CmdResult boxed =
      Uavloc("render --maps test-large --scenario test_large_L3_p5 --policy belief --drones 8 --out " + out);
  EXPECT_EQ(boxed.code, 0) << boxed.out;
  EXPECT_NE(boxed.out.find("crashed: drone 1 at step 1"), std::string::npos) << boxed.out;
  const CmdResult clean = Uavloc("render --maps test --scenario 0 --policy belief --out " + out);
  EXPECT_EQ(clean.code, 0) << clean.out;
  EXPECT_EQ(clean.out.find("crashed"), std::string::npos) << clean.out;
  std::filesystem::remove(out);
}

}  // namespace
}  // namespace uavloc
