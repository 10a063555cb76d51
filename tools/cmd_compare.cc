// `uavloc compare`: the README's results table, reproduced on the user's
// machine. For each swarm size and suite it evaluates the model
// deploy/models/index.tsv recommends (with its indexed config) beside the
// hand-made searchers in the same config, and prints one markdown table:
// success % / steps / crashes per episode, and the learned steps over the
// best searcher's. With --dds N=FILE the learned row of N drones is the DDS
// runtime's decentralized evaluation (a world and one agent process per
// drone, deploy/launch --eval-suite S --json) on the suite S it names,
// checked byte for byte against the in-process one. With --rollout N=K the
// `rollout` searcher (a lookahead that costs 30 ms to seconds per decision)
// flies K scenarios of each suite at N drones (every (size / K)-th, so that
// they spread over its layouts), beside its base searcher on the same K. Each
// policy's milliseconds per decision per drone (wall time inside
// Policy::Act on this machine) are in the table too.
//   uavloc compare [--task T] [--maps M...] [--drones N...] [--dds N=FILE]...
//                  [--rollout N=K]...
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "agent/search/baselines.h"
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
EvalProgress ProgressLine(const std::string& what);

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

// --dds N=FILE and --rollout N=K, by swarm size: `what` names the right side.
std::map<int, std::string> ParseSizeSpecs(const std::string& flag, const std::string& what,
                                          const std::vector<std::string>& specs) {
  std::map<int, std::string> out;
  for (const std::string& s : specs) {
    const size_t eq = s.find('=');
    int n = 0;
    try {
      n = eq == std::string::npos ? 0 : std::stoi(s.substr(0, eq));
    } catch (const std::exception&) {
    }
    if (n < 1 || eq + 1 >= s.size())
      throw std::invalid_argument(flag + " '" + s + "': expected N=" + what + " (N drones)");
    out[n] = s.substr(eq + 1);
  }
  return out;
}

// --rollout N=K: K >= 1 scenarios per suite.
std::map<int, int> ParseRollout(const std::vector<std::string>& specs) {
  std::map<int, int> out;
  for (const auto& [n, k] : ParseSizeSpecs("--rollout", "K", specs)) {
    int count = 0;
    try {
      count = std::stoi(k);
    } catch (const std::exception&) {
    }
    if (count < 1)
      throw std::invalid_argument("--rollout " + std::to_string(n) + "=" + k +
                                  ": K must be a number of scenarios >= 1");
    out[n] = count;
  }
  return out;
}

// The rollout's cells: success / steps / crashes on K scenarios spread evenly
// over the suite, its steps over its base's on the same K (taken from the
// base's run on the whole suite: an episode does not depend on the others of
// its batch), and its ms per decision. `searchers`: kSearchers' reports.
std::string RolloutCells(const std::vector<Scenario>& scenarios, int k, int drones,
                         const proto::Config& config, const std::vector<EvalReport>& searchers) {
  if (k == 0) return "– | – | –";
  if (!config.env().rollout().base_policy().empty())
    throw std::invalid_argument(
        "env.rollout.base_policy: compare sets the rollout beside a searcher base; run the "
        "rollout over a learned base with uavloc eval, or leave it empty");
  std::vector<Scenario> spread;
  const std::string base_name = RolloutBaseName(config.env());
  const EvalReport& base_report =
      searchers[size_t(std::find(kSearchers.begin(), kSearchers.end(), base_name) -
                       kSearchers.begin())];
  std::vector<EpisodeResult> base_episodes;
  const size_t count = std::min<size_t>(size_t(k), scenarios.size());
  for (size_t i = 0; i < count; ++i) {
    spread.push_back(scenarios[i * scenarios.size() / count]);
    base_episodes.push_back(base_report.episodes[i * scenarios.size() / count]);
  }
  auto rollout = MakeCliPolicy("rollout", config.env(), config.seed());
  const EvalReport r = Evaluate(*rollout, spread, drones, config.env(), false,
                                ProgressLine("compare rollout"));
  const EvalSummary b = Summarize(base_episodes);
  char ratio[32] = "–", buf[192];
  if (b.successes > 0 && r.overall.successes > 0)
    std::snprintf(ratio, sizeof ratio, "%.3f", r.overall.avg_steps / b.avg_steps);
  std::snprintf(buf, sizeof buf, "%s (%zu eps) | %s (`%s` %.2f) | %.1f", Cell(r.overall).c_str(),
                spread.size(), ratio, base_name.c_str(), b.avg_steps, MsPerDecision(r));
  return buf;
}

}  // namespace

int RunCompare(int argc, char** argv) {
  CLI::App app("The best shipped model per swarm size against the searchers (markdown table).",
               "uavloc compare");
  std::string task = "paper";
  std::vector<std::string> maps = {"test", "test-large"}, dds_specs, rollout_specs;
  std::vector<int> sizes = {1, 2, 4, 8};
  app.add_option("--task", task, "the index's task (paper, radio, multi, moving)");
  app.add_option("--maps", maps, "suites, one row each (" + SuiteNames() + ")");
  app.add_option("--drones", sizes, "swarm sizes, one row each")
      ->check(CLI::Range(1, kMaxDronesPerWorld));
  app.add_option("--dds", dds_specs,
                 "N=FILE: a DDS evaluation's --json file of N drones (deploy/launch ... "
                 "--eval-suite S --json); the learned row of N drones on S must equal it");
  app.add_option("--rollout", rollout_specs,
                 "N=K: the `rollout` searcher at N drones on K scenarios spread over each "
                 "suite, beside its base on the same K (it costs 30 ms to seconds a decision)");
  CLI11_PARSE(app, argc, argv);
  const std::map<int, std::string> dds = ParseSizeSpecs("--dds", "FILE", dds_specs);
  const std::map<int, int> rollout_sizes = ParseRollout(rollout_specs);

  std::cout << "| drones | suite | learned | ms | `rollout` | ÷ its base | ms | `belief` | `bayes` "
               "| `frontier` | oracle | learned ÷ best searcher |\n"
               "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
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
      std::vector<EvalReport> searchers;  // kSearchers' order
      double best = 1e300;
      for (const std::string& s : kSearchers) {
        auto p = MakeCliPolicy(s, config.env(), config.seed());
        searchers.push_back(Evaluate(*p, scenarios, n, config.env(), false));
        const EvalSummary& o = searchers.back().overall;
        if (s != "oracle" && o.successes > 0) best = std::min(best, o.avg_steps);
      }
      const auto k = rollout_sizes.find(n);
      const std::string rollout = RolloutCells(
          scenarios, k == rollout_sizes.end() ? 0 : k->second, n, config, searchers);
      char ratio[32], ms[32];
      std::snprintf(ratio, sizeof ratio, "%.3f", l.overall.avg_steps / best);
      std::snprintf(ms, sizeof ms, "%.3f", MsPerDecision(l));
      std::cout << "| " << n << " | `" << m << "` | " << Cell(l.overall) << dds_note << " | " << ms
                << " | " << rollout << " | " << Cell(searchers[0].overall) << " | "
                << Cell(searchers[1].overall) << " | " << Cell(searchers[2].overall) << " | "
                << Cell(searchers[3].overall, false) << " | " << ratio << " |\n";
    }
  }
  std::cout << "\nSuccess % / average steps of the successful episodes / crashes per episode, "
               "100 scenarios per suite, deterministic, the searchers in the model's config; "
               "ms: per decision per drone, wall time inside the policy on this machine; "
               "`rollout` on K scenarios spread over the suite (--rollout N=K; – not run), "
               "its steps over its base's on the same K. Models (deploy/models/index.tsv, task "
            << task << "):" << models << "\n";
  if (!mismatches.empty())
    throw std::runtime_error("the DDS evaluation in" + mismatches +
                             " differs from the in-process one");
  return 0;
}

}  // namespace uavloc::cli
