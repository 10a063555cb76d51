// Evaluation (contract in trainer/evaluate.h). One env per scenario, all stepped
// as one batch so a learned policy runs batched; no auto-reset. Each drone has a
// DroneView (replica, observation, reward bookkeeping) and its MapDeltas reach
// its env peers directly: env.share_map() switches the exchange, a delta is
// lost with probability env.map_delta_drop() (seeded per env), arrives
// env.map_delta_delay() steps late, and every env.map_full_sync_every() steps a
// drone sends its whole state (anti-entropy; DESIGN §4). Metrics follow the
// paper: success rate over scenarios, average steps over successful episodes;
// plus a Wilson 95% interval, steps / oracle, crashes and redundancy.
#include "trainer/evaluate.h"

#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

#include "agent/learned/delta_exchange.h"
#include "agent/search/baselines.h"
#include "agent/view/drone_view.h"
#include "common/map/shortest_path.h"
#include "common/sensing/links.h"
#include "world/suites.h"
#include "world/world.h"

namespace uavloc {
namespace {

// Evaluation is deterministic: env e draws signal noise and delta drops from
// a generator seeded kEvalSeed + e (the policy is seeded by its creator).
constexpr uint64_t kEvalSeed = 0x5eed0e7a1ULL;

// EvalReport's link statistics of one env after the exchange of a step.
void CountLinks(const LinkModel& links, const World& w, std::span<const DroneView> views,
                EvalReport* report) {
  const int n = w.drones();
  for (int r = 0; r < n; ++r) {
    const SensorReading& at = w.readings()[size_t(r)];
    if (!w.active()[size_t(r)]) continue;
    for (int s = 0; s < n; ++s) {
      if (s == r || !w.active()[size_t(s)]) continue;
      ++report->link_pairs;
      report->info_age_sum += double(at.step - views[size_t(r)].replica().PositionStep(s));
      if (!links.enabled()) continue;
      report->links_down += !views[size_t(r)].Hears(s);
      report->links_unreachable +=
          links.HearProbability(w.scenario().grid, w.positions()[size_t(s)], at.position) <= 0;
    }
  }
}

}  // namespace

EvalReport Evaluate(Policy& policy, const std::vector<Scenario>& scenarios, int drones,
                    const proto::EnvConfig& env, bool record_paths,
                    const EvalProgress& progress) {
  if (drones < 1) throw std::invalid_argument("Evaluate: drones must be >= 1");
  const int envs = int(scenarios.size());
  const int rows = envs * drones;
  // A learned policy gets the input groups it was trained with (coverage, belief);
  // the baselines ignore the observation, so they are spared the coverage scan.
  // The neighbour flags follow the swarm size.
  InputGroups inputs;
  if (policy.input_dim() > 0) inputs = InputGroupsOfWidth(policy.input_dim());
  inputs.neighbour = drones > 1 || env.neighbour_inputs();
  const int obs_dim = ObsDim(inputs);

  std::vector<World> worlds(envs, World(env));
  const LinkModel links(env);
  std::vector<DroneView> views(size_t(rows), DroneView(env, inputs));
  std::vector<std::mt19937_64> rngs;
  std::vector<DeltaExchange> exchange;
  rngs.reserve(size_t(envs));
  exchange.reserve(size_t(envs));
  std::vector<std::vector<uint8_t>> visited(envs);  // ground truth, any drone
  std::vector<int64_t> revisits(size_t(envs), 0), moves(size_t(envs), 0);
  EvalReport report;
  report.policy = policy.name();
  report.drones = drones;
  report.episodes.resize(size_t(envs));
  for (int e = 0; e < envs; ++e) {
    rngs.emplace_back(kEvalSeed + uint64_t(e));
    exchange.emplace_back(env, drones);
  }

  std::vector<float> obs(size_t(rows) * obs_dim);
  std::vector<DroneContext> ctx(rows);
  std::vector<int> actions(size_t(rows), 0);
  auto observe = [&](int e) {
    for (int d = 0; d < drones; ++d) {
      const int i = e * drones + d;
      views[i].Observe(worlds[e].readings()[d],
                       std::span(obs).subspan(size_t(i) * obs_dim, obs_dim));
    }
  };
  for (int e = 0; e < envs; ++e) {
    const Scenario& s = scenarios[size_t(e)];
    worlds[e].SetRng(&rngs[e]);
    worlds[e].Reset(s, drones, 0);
    visited[e].assign(size_t(s.grid.size()), 0);
    EpisodeResult& res = report.episodes[size_t(e)];
    res.scenario = s.name;
    res.layout = s.layout;
    res.oracle = OracleSteps(s, drones, env.detection());
    if (record_paths) res.paths.assign(size_t(drones), {});
    for (int d = 0; d < drones; ++d) {
      const SensorReading& r = worlds[e].readings()[d];
      views[e * drones + d].OnReset(r, drones, d);
      if (env.floor_plan()) views[e * drones + d].replica().SeedWalls(s.grid);
      visited[e][s.grid.Index(r.position)] = 1;
      if (record_paths) res.paths[d].push_back(r.position);
    }
    exchange[e].Exchange(0, std::span(views).subspan(size_t(e) * drones, drones), rngs[e]);
    CountLinks(links, worlds[e], std::span(views).subspan(size_t(e) * drones, drones), &report);
    observe(e);
  }

  std::vector<std::vector<Cell>> unfound(static_cast<size_t>(envs));  // the oracle's truth
  int running = envs;
  for (int step = 0; running > 0; ++step) {
    for (int e = 0; e < envs; ++e) {
      const World& w = worlds[e];
      unfound[e].clear();
      for (int t = 0; t < w.targets(); ++t)
        if (w.found_step()[size_t(t)] < 0) unfound[e].push_back(w.target_cells()[size_t(t)]);
      for (int d = 0; d < drones; ++d) {
        const int i = e * drones + d;
        ctx[i] = {&worlds[e].readings()[d], &views[i].replica(),
                  std::span<const float>(obs).subspan(size_t(i) * obs_dim, obs_dim), step == 0,
                  &scenarios[size_t(e)], {}, unfound[e]};
      }
    }
    for (const DroneContext& c : ctx) report.decisions += Decides(c);
    const auto act_start = std::chrono::steady_clock::now();
    policy.Act(envs, drones, ctx, actions);
    report.decide_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - act_start).count();
    for (int e = 0; e < envs; ++e) {
      World& w = worlds[e];
      if (w.done()) continue;
      const Grid& g = scenarios[size_t(e)].grid;
      w.Step(std::span<const int>(actions).subspan(size_t(e) * drones, drones));
      EpisodeResult& res = report.episodes[size_t(e)];
      for (int d = 0; d < drones; ++d) {
        const SensorReading& r = w.readings()[d];
        if (r.active && r.signal > 0 && res.first_heard < 0) {
          res.first_heard = w.step();
          res.heard_chebyshev = Chebyshev(r.position, w.target_cells()[0]);
        }
        views[e * drones + d].OnStep(r);
        if (!r.active) continue;  // crashed now or earlier: no move made
        uint8_t& v = visited[e][g.Index(r.position)];
        revisits[e] += v;
        v = 1;
        ++moves[e];
        if (record_paths) res.paths[d].push_back(r.position);
      }
      exchange[e].Exchange(w.step(), std::span(views).subspan(size_t(e) * drones, drones), rngs[e]);
      CountLinks(links, w, std::span(views).subspan(size_t(e) * drones, drones), &report);
      observe(e);
      if (w.done()) {
        --running;
        res.success = w.success();
        res.steps = w.step();
        res.crashes = w.crashes();
        if (record_paths)
          for (const SensorReading& r : w.readings()) res.final_heard.push_back(r.heard);
        SetFinds(w.found_step(), &res);
        report.crash_kinds += w.crash_kinds();
        report.delta_bytes += exchange[e].payload_bytes();
        report.drone_ticks += int64_t(drones) * w.step();
        res.redundancy = moves[e] > 0 ? double(revisits[e]) / double(moves[e]) : 0.0;
      }
    }
    if (progress) progress(envs - running, envs);
  }
  SummarizeReport(&report);
  return report;
}

std::vector<Scenario> LoadEvalScenarios(const proto::Config& config,
                                        const std::string& suite) {
  const SuiteOptions o = SuiteOptionsFor(config.topology().drones_per_world(), config.seed());
  std::vector<Scenario> scenarios =
      suite.empty() ? LoadSuite(config.eval().suite(), o) : LoadSuite(suite, o);
  const int cap = config.eval().max_scenarios();
  if (cap > 0 && int(scenarios.size()) > cap) scenarios.resize(size_t(cap));
  return scenarios;
}

}  // namespace uavloc
