// The model shelf end to end (tools/model_shelf.h, compiled into the uavloc
// binary only): deploy/models/index.tsv behind `eval --policy best`, a model
// run with its training env when no --config is given, a --config that makes
// it another drone refused unless --force-config, and `config --policy`.
// Runs the built binary (build/uavloc next to build/tests/) from the
// repository root, so the relative deploy/ paths and the policy names printed
// in the JSON are the same for every run. Skipped when the binary is not built.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace uavloc {
namespace {
namespace fs = std::filesystem;

std::string Binary() {
  const fs::path self = fs::read_symlink("/proc/self/exe");
  return (self.parent_path().parent_path() / "uavloc").string();
}

struct CmdResult {
  int code = -1;
  std::string out, err;  // stdout, stderr apart: the JSON is compared alone
};

// `env` (e.g. "UAVLOC_DATA_DIR=/tmp/x ") prefixes the command; the working
// directory is the repository root.
CmdResult Uavloc(const std::string& args, const std::string& env = "") {
  static int calls = 0;
  const fs::path err_file = fs::temp_directory_path() / ("uavloc_shelf_err_" +
                                                         std::to_string(::getpid()) + "_" +
                                                         std::to_string(++calls));
  const std::string cmd = std::string("cd '") + UAVLOC_SOURCE_DIR + "' && " + env + Binary() +
                          " " + args + " 2>'" + err_file.string() + "'";
  CmdResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_file);
  r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  fs::remove(err_file);
  return r;
}

struct IndexRow {
  std::string task, drones, config, model;
};

// deploy/models/index.tsv of the source tree, read here independently of the
// binary's parser (header, then task<TAB>drones<TAB>config<TAB>model).
std::vector<IndexRow> RealIndex() {
  std::ifstream in(fs::path(UAVLOC_SOURCE_DIR) / "deploy/models/index.tsv");
  std::vector<IndexRow> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream cells(line);
    IndexRow row;
    std::getline(cells, row.task, '\t');
    std::getline(cells, row.drones, '\t');
    std::getline(cells, row.config, '\t');
    std::getline(cells, row.model, '\t');
    rows.push_back(row);
  }
  return rows;
}

#define SKIP_WITHOUT_BINARY() \
  if (!fs::exists(Binary())) GTEST_SKIP() << Binary() << " not built"

// GIVEN swarm_both.pb WHEN eval runs it without --config and with the config
// it was trained from THEN the JSON is the same: the model brings its env and
// its swarm size (2 drones even without --drones).
TEST(CliModelShelf, ModelWithoutConfigRunsWithItsTrainingEnv) {
  SKIP_WITHOUT_BINARY();
  const std::string run = "eval --policy deploy/models/swarm_both.pb --maps test --limit 5 --json";
  const CmdResult as_trained = Uavloc(run + " --drones 2");
  const CmdResult with_config = Uavloc(run + " --drones 2 --config deploy/configs/swarm_both.textproto");
  ASSERT_EQ(as_trained.code, 0) << as_trained.err;
  ASSERT_EQ(with_config.code, 0) << with_config.err;
  EXPECT_EQ(as_trained.out.front(), '{') << as_trained.out;
  EXPECT_EQ(as_trained.out, with_config.out);
  const CmdResult no_drones = Uavloc(run);
  ASSERT_EQ(no_drones.code, 0) << no_drones.err;
  EXPECT_NE(no_drones.out.find("\"drones\":2"), std::string::npos) << no_drones.out;
}

// GIVEN radio.pb (trained with bayes behind its belief inputs) WHEN paper's
// config would run it with belief THEN eval refuses, naming the field, the
// trained value and the way out; with --force-config it runs.
TEST(CliModelShelf, ConfigThatMakesAnotherDroneIsRefusedUnlessForced) {
  SKIP_WITHOUT_BINARY();
  const std::string run = "eval --config deploy/configs/paper.textproto --policy "
                          "deploy/models/radio.pb --maps test-radio --limit 2";
  const CmdResult refused = Uavloc(run);
  EXPECT_NE(refused.code, 0) << refused.out;
  for (const char* expect : {"env.input_searcher", "\"bayes\"", "--force-config"})
    EXPECT_NE(refused.err.find(expect), std::string::npos) << expect << " in " << refused.err;
  const CmdResult forced = Uavloc(run + " --force-config");
  EXPECT_EQ(forced.code, 0) << forced.err;
  EXPECT_NE(forced.out.find("deploy/models/radio.pb"), std::string::npos) << forced.out;
}

// GIVEN the index's row for paper at 2 drones WHEN `--policy best` runs THEN
// its JSON equals a run of that row's model with that row's config (forced,
// as best runs every indexed pair), and stderr says which pair it took.
TEST(CliModelShelf, BestIsTheIndexedModelWithItsIndexedConfig) {
  SKIP_WITHOUT_BINARY();
  const IndexRow* paper2 = nullptr;
  const std::vector<IndexRow> rows = RealIndex();
  for (const IndexRow& row : rows)
    if (row.task == "paper" && row.drones == "2") paper2 = &row;
  ASSERT_NE(paper2, nullptr) << "deploy/models/index.tsv has no paper/2 row";
  const std::string maps = " --drones 2 --maps test --limit 5 --json";
  const CmdResult best = Uavloc("eval --policy best" + maps);
  const CmdResult direct = Uavloc("eval --policy " + paper2->model + " --config " +
                                  paper2->config + " --force-config" + maps);
  ASSERT_EQ(best.code, 0) << best.err;
  ASSERT_EQ(direct.code, 0) << direct.err;
  EXPECT_EQ(best.out, direct.out);
  EXPECT_NE(best.out.find("\"policy\":\"" + paper2->model + "\""), std::string::npos) << best.out;
  EXPECT_NE(best.err.find(paper2->model), std::string::npos) << best.err;
  EXPECT_NE(best.err.find(paper2->config), std::string::npos) << best.err;
}

// GIVEN sizes and tasks the index lacks, or best without --drones or with a
// --config of its own WHEN eval runs THEN it fails; a missing size lists
// what the index has.
TEST(CliModelShelf, BestFailsForWhatTheIndexLacks) {
  SKIP_WITHOUT_BINARY();
  const CmdResult three = Uavloc("eval --policy best --drones 3 --maps test --limit 1");
  EXPECT_NE(three.code, 0);
  for (const IndexRow& row : RealIndex()) {
    const std::string entry = row.task + " " + row.drones;
    EXPECT_NE(three.err.find(entry), std::string::npos) << entry << " in " << three.err;
  }
  const CmdResult nope = Uavloc("eval --policy best --task nope --drones 2 --maps test --limit 1");
  EXPECT_NE(nope.code, 0);
  EXPECT_NE(nope.err.find("task nope"), std::string::npos) << nope.err;
  const CmdResult no_drones = Uavloc("eval --policy best --maps test --limit 1");
  EXPECT_NE(no_drones.code, 0);
  EXPECT_NE(no_drones.err.find("--drones"), std::string::npos) << no_drones.err;
  const CmdResult own_config = Uavloc(
      "eval --policy best --drones 2 --maps test --limit 1 --config deploy/configs/paper.textproto");
  EXPECT_NE(own_config.code, 0);
  EXPECT_NE(own_config.err.find("drop --config"), std::string::npos) << own_config.err;
}

// GIVEN an index with a bad header, a row of 3 columns, drones "x" or a
// repeated (task, drones) WHEN --policy best reads it (UAVLOC_DATA_DIR) THEN
// the error names index.tsv and the offending line.
TEST(CliModelShelf, MalformedIndexNamesFileAndLine) {
  SKIP_WITHOUT_BINARY();
  const std::string header = "task\tdrones\tconfig\tmodel\n";
  const std::string good = "paper\t2\tdeploy/configs/a.textproto\tdeploy/models/a.pb\n";
  const struct {
    const char* name;
    std::string text;
    const char* expect;
  } cases[] = {
      {"bad_header", "task drones config model\n" + good, "index.tsv:1:"},
      {"three_columns", header + good + "paper\t4\tdeploy/configs/a.textproto\n", "index.tsv:3:"},
      {"drones_x", header + "paper\tx\tdeploy/configs/a.textproto\tdeploy/models/a.pb\n",
       "index.tsv:2:"},
      {"repeated_row", header + good + "# comment\n" + good, "index.tsv:4:"},
  };
  const fs::path base = fs::temp_directory_path() / ("uavloc_shelf_" + std::to_string(::getpid()));
  for (const auto& c : cases) {
    const fs::path root = base / c.name;
    fs::create_directories(root / "deploy/models");
    std::ofstream(root / "deploy/models/index.tsv") << c.text;
    const CmdResult r = Uavloc("eval --policy best --drones 2 --maps test --limit 1",
                               "UAVLOC_DATA_DIR='" + root.string() + "' ");
    EXPECT_NE(r.code, 0) << c.name;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
  }
  fs::remove_all(base);
}

// GIVEN every row of the real index WHEN checked THEN its config and model
// exist, and `--policy best` runs it on its task's test suite.
TEST(CliModelShelf, EveryIndexRowExistsAndRuns) {
  SKIP_WITHOUT_BINARY();
  const std::map<std::string, std::string> suite = {
      {"paper", "test"}, {"radio", "test-radio"}, {"multi", "test-multi"}, {"moving", "test-moving"},
      {"links", "test"}};
  const std::vector<IndexRow> rows = RealIndex();
  ASSERT_FALSE(rows.empty());
  for (const IndexRow& row : rows) {
    const std::string name = row.task + " " + row.drones;
    EXPECT_TRUE(fs::is_regular_file(fs::path(UAVLOC_SOURCE_DIR) / row.config)) << name << ": " << row.config;
    EXPECT_TRUE(fs::is_regular_file(fs::path(UAVLOC_SOURCE_DIR) / row.model)) << name << ": " << row.model;
    const auto maps = suite.find(row.task);
    if (maps == suite.end()) {
      ADD_FAILURE() << name << ": task with no test suite here; add it to this test";
      continue;
    }
    const CmdResult r = Uavloc("eval --policy best --task " + row.task + " --drones " +
                               row.drones + " --maps " + maps->second + " --limit 1 --json");
    EXPECT_EQ(r.code, 0) << name << ": " << r.err;
    EXPECT_NE(r.out.find("\"drones\":" + row.drones + ","), std::string::npos) << name << ": " << r.out;
  }
}

// GIVEN swarm_both.pb WHEN `config --policy` reads one field of its training
// config THEN it prints that value.
TEST(CliModelShelf, ConfigPolicyPrintsTheTrainingConfig) {
  SKIP_WITHOUT_BINARY();
  const CmdResult r =
      Uavloc("config --policy deploy/models/swarm_both.pb --get env.joint_belief_inputs");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "true\n");
}

// GIVEN two models trained with different envs WHEN one eval without --config
// runs both THEN it refuses, naming both files.
TEST(CliModelShelf, ModelsTrainedWithOtherEnvsAreNotRunTogether) {
  SKIP_WITHOUT_BINARY();
  const CmdResult r = Uavloc(
      "eval --policy deploy/models/swarm_both.pb deploy/models/radio.pb --maps test --limit 1");
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.err.find("deploy/models/swarm_both.pb"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("deploy/models/radio.pb"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("env.input_searcher"), std::string::npos) << r.err;
}

// The number after `"key":` in a JSON line (-1 when absent).
double JsonNumber(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\":");
  return at == std::string::npos ? -1 : std::stod(json.substr(at + key.size() + 3));
}

// GIVEN `compare --rollout 1=1` WHEN it runs THEN its row has the rollout's
// cells, equal to `eval --policy rollout` (and its base `belief`) on the
// suite's first scenario in the index's config; a bad N=K names the flag.
TEST(CliModelShelf, CompareRunsTheRolloutOnKScenarios) {
  SKIP_WITHOUT_BINARY();
  const CmdResult table = Uavloc("compare --maps test --drones 1 --rollout 1=1");
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("| `rollout` | ÷ its base | ms |"), std::string::npos) << table.out;
  const std::string run = "eval --config deploy/configs/swarm_imitation.textproto --maps test "
                          "--drones 1 --limit 1 --json --policy ";
  const CmdResult rollout = Uavloc(run + "rollout"), belief = Uavloc(run + "belief");
  ASSERT_EQ(rollout.code, 0) << rollout.err;
  ASSERT_EQ(belief.code, 0) << belief.err;
  const double r = JsonNumber(rollout.out, "avg_steps"), b = JsonNumber(belief.out, "avg_steps");
  ASSERT_GT(r, 0) << rollout.out;
  ASSERT_GT(b, 0) << belief.out;
  char cells[128];
  std::snprintf(cells, sizeof cells, "| 100 / %.2f / 0.00 (1 eps) | %.3f (`belief` %.2f) |", r,
                r / b, b);
  EXPECT_NE(table.out.find(cells), std::string::npos) << cells << " in " << table.out;
  for (const char* bad : {"1=0", "1=x", "x=2", "2"}) {
    const CmdResult r = Uavloc(std::string("compare --maps test --drones 1 --rollout ") + bad);
    EXPECT_NE(r.code, 0) << bad;
    EXPECT_NE(r.err.find("--rollout"), std::string::npos) << bad << ": " << r.err;
  }
}

}  // namespace
}  // namespace uavloc
