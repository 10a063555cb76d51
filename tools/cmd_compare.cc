// `uavloc compare`: the README's results table, reproduced on the user's
// machine. For each swarm size and suite it evaluates the model
// deploy/models/index.tsv recommends (with its indexed config) beside the
// hand-made searchers in the same config, and prints one markdown table:
// success % / steps / crashes per episode, and the learned steps over the
// best searcher's. With --dds N=FILE the learned row of N drones is the DDS
// runtime's decentralized evaluation (a world and one agent process per
// drone, deploy/launch --eval-suite S --json) on the suite S it names,
// checked byte for byte against the in-process one.
//   uavloc compare [--task T] [--maps M...] [--drones N...] [--dds N=FILE]...
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "common/config.h"
#include "common/report/eval_format.h"
#include "tools/commands.h"
#include "tools/model_shelf.h"
#include "trainer/evaluate.h"
#include "world/suites.h"

namespace uavloc::cli {

std::unique_ptr<Policy> MakeCliPolicy(const std::string& spec, const proto::EnvConfig& env,
                                      uint64_t seed, bool deterministic = true);
std::vector<Scenario> LoadCliMaps(const std::vector<std::string>& maps, int drones, int placements,
                                  uint64_t seed);
std::string ShortPath(const std::string& path);

namespace {

const std::vector<std::string> kSearchers = {"belief", "bayes", "frontier", "oracle"};

std::string Cell(const EvalSummary& s, bool with_crashes = true) {
  char buf[64];
  if (with_crashes)
    std::snprintf(buf, sizeof buf, "%.0f / %.2f / %.2f", 100 * s.success_rate, s.avg_steps,
                  s.crashes_per_episode);
  else
    std::snprintf(buf, sizeof buf, "%.0f / %.2f", 100 * s.success_rate, s.avg_steps);
  return buf;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--dds: cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// --dds N=FILE, by swarm size.
std::map<int, std::string> ParseDds(const std::vector<std::string>& specs) {
  std::map<int, std::string> out;
  for (const std::string& s : specs) {
    const size_t eq = s.find('=');
    int n = 0;
    try {
      n = eq == std::string::npos ? 0 : std::stoi(s.substr(0, eq));
    } catch (const std::exception&) {
    }
    if (n < 1) throw std::invalid_argument("--dds '" + s + "': expected N=FILE (N drones)");
    out[n] = s.substr(eq + 1);
  }
  return out;
}

}  // namespace

int RunCompare(int argc, char** argv) {
  CLI::App app("The best shipped model per swarm size against the searchers (markdown table).",
               "uavloc compare");
  std::string task = "paper";
  std::vector<std::string> maps = {"test", "test-large"}, dds_specs;
  std::vector<int> sizes = {1, 2, 4, 8};
  app.add_option("--task", task, "the index's task (paper, radio, multi, moving)");
  app.add_option("--maps", maps, "suites, one row each (" + SuiteNames() + ")");
  app.add_option("--drones", sizes, "swarm sizes, one row each")
      ->check(CLI::Range(1, kMaxDronesPerWorld));
  app.add_option("--dds", dds_specs,
                 "N=FILE: a DDS evaluation's --json file of N drones (deploy/launch ... "
                 "--eval-suite S --json); the learned row of N drones on S must equal it");
  CLI11_PARSE(app, argc, argv);
  const std::map<int, std::string> dds = ParseDds(dds_specs);

  std::cout << "| drones | suite | learned | `belief` | `bayes` | `frontier` | oracle | "
               "learned ÷ best searcher |\n|---|---|---|---|---|---|---|---|\n";
  std::string models, mismatches;
  for (int n : sizes) {
    const IndexRow row = FindBestModel(task, n);
    const proto::Config config = LoadConfig(ShortPath(row.config));
    const std::string model = ShortPath(row.model);
    models += "\n- " + std::to_string(n) + " drone" + (n > 1 ? "s" : "") + ": `" + model +
              "` with `" + ShortPath(row.config) + "`";
    for (const std::string& m : maps) {
      const std::vector<Scenario> scenarios = LoadCliMaps({m}, n, 10, config.seed());
      std::cerr << "compare: " << n << " drones, " << m << ": " << model << " and "
                << kSearchers.size() << " searchers on " << scenarios.size() << " scenarios\n";
      auto learned = MakeCliPolicy(model, config.env(), config.seed());
      const EvalReport l = Evaluate(*learned, scenarios, n, config.env(), false);
      std::string dds_note;
      const auto it = dds.find(n);
      const std::string dds_json = it == dds.end() ? "" : ReadFile(it->second);
      if (dds_json.find("\"maps\":\"" + m + "\"") != std::string::npos) {
        const bool same = dds_json == EvalReportJson(l, m);
        dds_note = same ? " (DDS)" : " (DDS differs!)";
        if (!same) mismatches += " " + it->second;
      }
      std::vector<EvalSummary> base;
      double best = 1e300;
      for (const std::string& s : kSearchers) {
        auto p = MakeCliPolicy(s, config.env(), config.seed());
        base.push_back(Evaluate(*p, scenarios, n, config.env(), false).overall);
        if (s != "oracle" && base.back().successes > 0)
          best = std::min(best, base.back().avg_steps);
      }
      char ratio[32];
      std::snprintf(ratio, sizeof ratio, "%.3f", l.overall.avg_steps / best);
      std::cout << "| " << n << " | `" << m << "` | " << Cell(l.overall) << dds_note << " | "
                << Cell(base[0]) << " | " << Cell(base[1]) << " | " << Cell(base[2]) << " | "
                << Cell(base[3], false) << " | " << ratio << " |\n";
    }
  }
  std::cout << "\nSuccess % / average steps of the successful episodes / crashes per episode, "
               "100 scenarios per suite, deterministic, the searchers in the model's config. "
               "Models (deploy/models/index.tsv, task "
            << task << "):" << models << "\n";
  if (!mismatches.empty())
    throw std::runtime_error("the DDS evaluation in" + mismatches +
                             " differs from the in-process one");
  return 0;
}

}  // namespace uavloc::cli
