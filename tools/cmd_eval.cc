// `uavloc eval` (DESIGN §5): runs baselines and/or learned policies on a map
// suite and prints the paper's table (one row per policy) plus a per-layout
// breakdown of each, or one JSON object per policy (one per line).
//   uavloc eval --policy P... --maps M... [--drones N] [--json] [--config F]
//               [--set k=v]... [--placements K] [--seed S] [--limit K]
//               [--render-dir D] [--force-config] [--task T]
// `--policy best` is the model deploy/models/index.tsv recommends for --task
// and --drones, run with its indexed config (tools/model_shelf.h). Without
// --config a model runs with the env it was trained with. The helpers below
// (maps and policy from the command line) are shared with tools/cmd_render.cc.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "agent/search/baselines.h"
#include "agent/learned/learned_policy.h"
#include "common/config.h"
#include "common/report/render.h"
#include "tools/commands.h"
#include "tools/model_shelf.h"
#include "trainer/evaluate.h"
#include "common/report/eval_format.h"
#include "world/suites.h"

namespace uavloc::cli {

// Relative to the working directory when below it (table rows stay short).
// Shared with tools/cmd_compare.cc.
std::string ShortPath(const std::string& path) {
  const std::string rel = std::filesystem::proximate(path).string();
  return rel.rfind("..", 0) == 0 ? path : rel;
}

bool IsBaselineName(const std::string& spec) {
  return MakeBaselinePolicy(spec, proto::EnvConfig(), 1) != nullptr;
}

bool IsPolicyFile(const std::string& spec) {
  return !IsBaselineName(spec) && std::filesystem::is_regular_file(spec);
}

std::vector<std::string> PolicyFiles(const std::vector<std::string>& specs) {
  std::vector<std::string> files;
  for (const std::string& s : specs)
    if (IsPolicyFile(s)) files.push_back(s);
  return files;
}

// A baseline by name, else a checkpoint / exported policy file.
std::unique_ptr<Policy> MakeCliPolicy(const std::string& spec, const proto::EnvConfig& env,
                                      uint64_t seed, bool deterministic) {
  if (auto p = MakeBaselinePolicy(spec, env, seed)) return p;
  if (!std::filesystem::is_regular_file(spec)) {
    throw std::invalid_argument("--policy '" + spec + "': expected one of " + kBaselineNames +
                                ", or a checkpoint / policy file (no such file)");
  }
  return LoadLearnedPolicy(spec, env, deterministic, seed);
}

// The scenarios of --maps with at least `drones` starts each.
std::vector<Scenario> LoadCliMaps(const std::vector<std::string>& maps, int drones, int placements,
                                  uint64_t seed) {
  SuiteOptions opt = SuiteOptionsFor(drones, seed);
  opt.placements = placements;
  std::vector<Scenario> scenarios;
  try {
    scenarios = LoadSuite(maps, opt);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--maps: ") + e.what());
  }
  if (scenarios.empty()) throw std::invalid_argument("--maps: no scenario found");
  for (const Scenario& s : scenarios) {
    if (int(s.starts.size()) < drones) {
      throw std::invalid_argument("--drones " + std::to_string(drones) + ": scenario '" + s.name +
                                  "' has only " + std::to_string(s.starts.size()) + " starts");
    }
  }
  return scenarios;
}

// Progress on stderr for a long evaluation: after 10 s, every 10 s, the
// episodes finished, their rate and the time left at that rate.
EvalProgress ProgressLine(const std::string& what) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  auto next = std::make_shared<double>(10.0);
  return [what, start, next](int finished, int total) {
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    if (s < *next || finished >= total) return;
    *next = s + 10.0;
    char line[160];
    const double rate = finished / s;
    if (finished > 0) {
      std::snprintf(line, sizeof line, "%d / %d episodes, %.0f s, %.2f episodes/s, ETA %.0f s",
                    finished, total, s, rate, (total - finished) / rate);
    } else {
      std::snprintf(line, sizeof line, "%d / %d episodes, %.0f s", finished, total, s);
    }
    std::cerr << what << ": " << line << "\n";
  };
}

// Renders episode results of `report` (record_paths) as DIR/<scenario>.png.
void RenderEpisodes(const std::string& dir, const std::vector<Scenario>& scenarios,
                    const EvalReport& report, const proto::EnvConfig& env) {
  std::filesystem::create_directories(dir);
  for (size_t i = 0; i < scenarios.size(); ++i) {
    EpisodeDrawing d;
    d.scenario = &scenarios[i];
    d.paths = report.episodes[i].paths;
    d.radii = {env.signal().strong_radius(), env.signal().moderate_radius(),
               env.signal().weak_radius()};
    RenderEpisode((std::filesystem::path(dir) / (scenarios[i].name + ".png")).string(), d);
  }
}

int RunEval(int argc, char** argv) {
  CLI::App app("Evaluate a policy on a map suite (paper metrics).", "uavloc eval");
  std::string config_path, render_dir, task = "paper";
  std::vector<std::string> policy_specs, maps, sets;
  int drones = 0, placements = 10, limit = 0;
  int64_t seed = -1;
  bool json = false, delta_stats = false, force_config = false, timing = false, phases = false,
       floor_plan = false, episodes = false;
  app.add_option("--policy", policy_specs,
                 std::string("baselines (") + kBaselineNames +
                     ") and/or checkpoint / policy files; one table row each; `best`: the "
                     "model deploy/models/index.tsv names for --task and --drones")
      ->required();
  app.add_option("--task", task, "with --policy best: the index's task (paper, radio, multi, "
                 "moving; default paper)");
  app.add_flag("--force-config", force_config,
               "run a model with --config even where it makes it another drone than trained "
               "(the searcher behind its belief inputs, masks, shared readings)");
  app.add_option("--maps", maps,
                 "suite name (" + SuiteNames() + "), directory or map files")
      ->required();
  app.add_option("--drones", drones, "drones per env (default: config topology.drones_per_world)")
      ->check(CLI::Range(1, kMaxDronesPerWorld));
  app.add_flag("--json", json, "print one JSON object instead of the table");
  app.add_flag("--episodes", episodes,
               "with --json: also every episode's result (\"episode_results\"), e.g. for "
               "paired comparisons of two policies on the same scenarios");
  app.add_flag("--timing", timing,
               "also print the wall time per decision per drone inside the policy");
  app.add_flag("--phases", phases,
               "also print the steps before the first hearing (s > 0) and after it");
  app.add_flag("--floor-plan", floor_plan,
               "every drone's map replica starts with the scenario's walls (what a floor plan "
               "would give; in-process only): the same as --set env.floor_plan=true");
  app.add_flag("--delta-stats", delta_stats,
               "also print MapDelta bytes per drone and tick and drone-drone crashes");
  app.add_option("--config", config_path, "experiment config (text-format proto)");
  app.add_option("--set", sets, "override a config field, a.b=value (repeatable)");
  app.add_option("--placements", placements, "placements per bare .map file")
      ->check(CLI::Range(1, 1000));
  app.add_option("--seed", seed, "seed of the policy and of placements (default: config seed)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--limit", limit, "evaluate only the first K scenarios (0 = all)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--render-dir", render_dir, "also write each episode as DIR/<scenario>.png");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  if (!render_dir.empty() && policy_specs.size() != 1)
    throw std::invalid_argument("--render-dir: give exactly one --policy (got " +
                                std::to_string(policy_specs.size()) + ")");
  for (std::string& spec : policy_specs) {
    if (spec != "best") continue;
    if (drones == 0) throw std::invalid_argument("--policy best: give --drones N");
    if (!config_path.empty())
      throw std::invalid_argument("--policy best runs with its indexed config; drop --config " +
                                  config_path);
    const IndexRow row = FindBestModel(task, drones);
    spec = ShortPath(row.model);
    config_path = ShortPath(row.config);
    force_config = true;  // the index pairs them on purpose (swarm_joint_8 runs swarm_imitation)
    std::cerr << "--policy best (" << task << ", " << drones << " drones): " << spec
              << " with --config " << config_path << "\n";
  }
  if (floor_plan) sets.push_back("env.floor_plan=true");
  const proto::Config config =
      ResolveEvalConfig(config_path, sets, PolicyFiles(policy_specs), force_config);
  if (drones == 0) drones = std::max(1, config.topology().drones_per_world());
  const uint64_t s = seed >= 0 ? uint64_t(seed) : config.seed();
  std::vector<Scenario> scenarios = LoadCliMaps(maps, drones, placements, s);
  if (limit > 0 && size_t(limit) < scenarios.size()) scenarios.resize(size_t(limit));
  // Every policy is built before any runs, so a bad name fails at once.
  // eval.deterministic (default true): argmax; false samples from the policy.
  std::vector<std::unique_ptr<Policy>> policies;
  for (const std::string& spec : policy_specs)
    policies.push_back(MakeCliPolicy(spec, config.env(), s, config.eval().deterministic()));
  std::vector<EvalReport> reports;
  for (auto& policy : policies) {
    reports.push_back(Evaluate(*policy, scenarios, drones, config.env(), !render_dir.empty(),
                               ProgressLine("eval " + policy->name())));
  }
  if (!render_dir.empty()) RenderEpisodes(render_dir, scenarios, reports[0], config.env());

  std::string maps_joined;
  for (const auto& m : maps) maps_joined += (maps_joined.empty() ? "" : ",") + m;
  if (json) {
    for (const EvalReport& report : reports)
      std::cout << EvalReportJson(report, maps_joined, episodes) << "\n";
  } else {
    std::cout << "maps: " << maps_joined << "\n" << FormatEvalTable(reports);
    for (const EvalReport& report : reports)
      std::cout << "\nper layout (" << report.policy << "):\n" << FormatLayoutTable(report);
  }
  if (timing) {
    // docs/rollout.md: what a decision costs (wall time inside Policy::Act).
    for (const EvalReport& r : reports) {
      std::cout << "timing " << r.policy << ": drones " << r.drones << ", ms per decision per drone "
                << MsPerDecision(r) << ", decisions " << r.decisions << "\n";
    }
  }
  if (phases) {
    for (const EvalReport& r : reports) std::cout << FormatPhases(r) << "\n";
  }
  if (delta_stats) {
    // docs/swarm-scaling.md: what the exchange weighs and which crashes remain.
    for (const EvalReport& r : reports) {
      const double ticks = double(std::max<int64_t>(1, r.drone_ticks));
      const double eps = double(std::max<size_t>(1, r.episodes.size()));
      std::cout << "delta-stats " << r.policy << ": drones " << r.drones
                << ", MapDelta payload bytes per drone per tick " << double(r.delta_bytes) / ticks
                << ", drone-drone crashes per episode " << double(r.crash_kinds.drone()) / eps
                << ", drone ticks " << r.drone_ticks << "\n";
      // docs/links.md: who heard whom, and how old each drone's news of its peers was.
      const double pairs = double(std::max<int64_t>(1, r.link_pairs));
      std::cout << "link-stats " << r.policy << ": links down " << 100.0 * double(r.links_down) / pairs
                << " % (out of reach " << 100.0 * double(r.links_unreachable) / pairs
                << " %), age of the newest information per peer " << r.info_age_sum / pairs
                << " steps, pairs " << r.link_pairs << "\n";
      const CrashKinds& k = r.crash_kinds;
      std::cout << "crash-kinds " << r.policy << " (per episode): obstacle "
                << double(k.obstacle) / eps << ", entered a cell a lower id entered this step "
                << double(k.entered) / eps << " (of which that drone was not adjacent "
                << double(k.entered_unseen) / eps << "), into a higher id's cell "
                << double(k.held) / eps << "\n";
    }
  }
  return 0;
}

}  // namespace uavloc::cli
