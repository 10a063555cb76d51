// `rollout`: one step of lookahead on a hand-made base searcher (Bertsekas,
// "Rollout, Policy Iteration, and Distributed Reinforcement Learning", 2020;
// Tesauro & Galperin 1996). For each move the drone may make (MoveSafe), the
// expected steps until the swarm localizes the target are estimated by
// simulating the base searcher, copied with its memory (Policy::Clone), from
// the state the move leads to, on `samples` target placements drawn from the
// drone's posterior (TargetPosterior: its readings, the replica's walls;
// never the ground truth). Every move sees the same placements and the same
// noise draws (common random numbers), so the comparison between moves is not
// drowned in sampling noise. A simulation stops at `horizon` steps and adds
// cost_to_go_scale x the BFS distance from the nearest drone to a cell that
// localizes the target. The move of least mean cost wins; the base move wins
// ties, so where the simulations cannot tell moves apart rollout flies as its
// base does.
// A move replaces the base move only when it saves min_gain expected steps
// and, with sampled placements or drawn walls, switch_z standard errors of
// the paired difference: the simulated building is a guess where the replicas
// know nothing (unknown_wall_rate), and on `val` smaller savings were often
// walls not yet seen (docs/rollout.md). On `test` rollout still needs 1.03x
// its base's steps with one drone: the cost improvement property does not
// hold for this model yet. The simulations: RolloutSim (agent/search/rollout_sim.h).
// env.rollout.base_policy: a learned policy as the base (policy rollout, one
// drone), made by the loader the learner's library registers.
// Swarms: multiagent rollout (Bertsekas 2020, IEEE/CAA JAS 8(2)) — drones
// improve one at a time in id order, each fixing the moves already chosen for
// lower ids and the base moves of higher ids, so the work grows linearly with
// the swarm. Everything a drone's choice depends on is its replica and the
// readings in it, so a drone planning alone (DroneView, plan_only peers)
// recomputes the lower ids' choices and reaches the same joint move.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "agent/search/baselines.h"
#include "agent/search/goal_search.h"
#include "agent/search/rollout_sim.h"
#include "agent/search/target_posterior.h"
#include "world/map_gen.h"

namespace uavloc {
namespace {

// One env's memory: the base searcher fed every real reading (its clones
// start from it), the posterior placements are drawn from, targets found.
struct EnvMemory {
  std::unique_ptr<Policy> base;
  TargetPosterior posterior;
  std::mt19937_64 rng;
  uint64_t episode_seed = 0;  // seeds the drawn buildings unless redrawn each step
  int found = 0;
  // The last decision's costs per drone (Policy::MoveCosts): expected steps
  // over the chosen move's, +inf where a move was not priced.
  std::vector<std::array<float, kNumActions>> move_costs;
};

// Buffers of one worker thread.
struct Worker {
  RolloutSim sim;
  std::vector<int> base_actions, sim_to_real, first;
  std::vector<Cell> cells;
  std::vector<double> base_cost, cost;
};

// env.rollout.base_policy's maker (SetRolloutBaseLoader); set once by main().
RolloutBaseLoader g_base_loader = nullptr;

void CheckOptions(const proto::RolloutConfig& o, const std::string& base) {
  auto range = [](const char* field, double v, double lo, double hi) {
    if (v >= lo && v <= hi) return;
    std::ostringstream msg;
    msg << "env.rollout." << field << ": " << v << " out of range " << lo << ".." << hi;
    throw std::invalid_argument(msg.str());
  };
  if (o.base_policy().empty() && base != "belief" && base != "bayes")
    throw std::invalid_argument("env.rollout.base: '" + base +
                                "' cannot be simulated; expected belief or bayes (or empty)");
  range("samples", o.samples(), 1, 256);
  range("horizon", o.horizon(), 1, 10000);
  range("sweep_horizon", o.sweep_horizon(), 1, 10000);
  range("threads", o.threads(), 1, 64);
  range("cost_to_go_scale", o.cost_to_go_scale(), 0, 1e6);
  range("crash_penalty", o.crash_penalty(), 0, 1e6);
  range("switch_z", o.switch_z(), 0, 1e6);
  range("min_gain", o.min_gain(), 0, 1e6);
  range("unknown_wall_rate", o.unknown_wall_rate(), 0, 0.9);
  range("wall_samples", o.wall_samples(), 1, 64);
  range("line_continue", o.line_continue(), 0, 0.99);
  range("approach_scale", o.approach_scale(), 0, 100);
  range("approach_offset", o.approach_offset(), -100, 100);
  if (o.wall_prior() != "cells" && o.wall_prior() != "floor_plan" && o.wall_prior() != "lines")
    throw std::invalid_argument("env.rollout.wall_prior: '" + o.wall_prior() +
                                "' unknown; expected cells, floor_plan or lines");
}

class RolloutPolicy final : public Policy {
 public:
  RolloutPolicy(const proto::EnvConfig& env, uint64_t seed) : env_(env), seed_(seed) {
    base_name_ = RolloutBaseName(env);
    CheckOptions(env.rollout(), base_name_);
    if (!env.rollout().base_policy().empty()) {
      if (!g_base_loader)
        throw std::invalid_argument("env.rollout.base_policy: '" + env.rollout().base_policy() +
                                    "': this program cannot fly a learned base (only uavloc "
                                    "can); leave it empty to fly env.rollout.base");
      make_learned_base_ = g_base_loader(env);  // the file is read once
    }
    workers_.resize(size_t(env.rollout().threads()));
  }
  std::string name() const override { return "rollout"; }
  bool MoveCosts(int env, int drone, std::span<float> out) const override {
    if (env < 0 || size_t(env) >= memory_.size() || out.size() < size_t(kNumActions)) return false;
    const auto& costs = memory_[size_t(env)]->move_costs;
    if (drone < 0 || size_t(drone) >= costs.size()) return false;
    std::copy(costs[size_t(drone)].begin(), costs[size_t(drone)].end(), out.begin());
    return true;
  }

  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    if (make_learned_base_ && drones != 1)
      throw std::invalid_argument(
          "env.rollout.base_policy: a learned base flies one drone only (a peer's recurrent "
          "state is private to it, so no drone can simulate its network); got " +
          std::to_string(drones) + " drones");
    while (int(memory_.size()) < envs) {
      memory_.push_back(std::make_unique<EnvMemory>());
      memory_.back()->base =
          make_learned_base_ ? make_learned_base_() : MakeBaselinePolicy(base_name_, env_, seed_);
    }
    // Checked here, not in a worker thread, so that the error reaches the caller.
    for (const DroneContext& c : ctx) {
      if (env_.rollout().diagnostic_true_walls() && !c.privileged)
        throw std::invalid_argument(
            "env.rollout.diagnostic_true_walls: needs the true building, which only uavloc "
            "eval and an in-process teacher give a policy; set it false (the default)");
    }
    deciding_.clear();
    ForEachDecidingEnv(envs, drones, ctx, actions,
                       [&](int e, auto, auto) { deciding_.push_back(e); });
    // Envs are independent: any split over threads gives the same actions.
    auto work = [&](int w) {
      for (size_t i = size_t(w); i < deciding_.size(); i += workers_.size()) {
        const int e = deciding_[i];
        Decide(*memory_[size_t(e)], ctx.subspan(size_t(e) * drones, drones),
               actions.subspan(size_t(e) * drones, drones), workers_[size_t(w)]);
      }
    };
    const int threads = int(std::min(workers_.size(), deciding_.size()));
    std::vector<std::thread> pool;
    for (int w = 1; w < threads; ++w) pool.emplace_back(work, w);
    work(0);
    for (std::thread& t : pool) t.join();
  }

 private:
  // Feeds this step's readings to the posterior (as `bayes` does).
  void Observe(EnvMemory& m, std::span<const DroneContext> env_ctx) const;
  void Decide(EnvMemory& m, std::span<const DroneContext> env_ctx, std::span<int> env_actions,
              Worker& w) const;
  // The move of least expected cost for drone d (lower ids' moves fixed);
  // `costs` gets each safe move's cost over it (MoveCosts).
  int BestMove(std::span<const DroneContext> env_ctx, std::span<int> env_actions, int d,
               Worker& w, std::array<float, kNumActions>* costs) const;

  proto::EnvConfig env_;
  uint64_t seed_;
  std::string base_name_;
  RolloutBaseMaker make_learned_base_;  // env.rollout.base_policy's; empty: base_name_
  std::vector<std::unique_ptr<EnvMemory>> memory_;
  std::vector<Worker> workers_;
  std::vector<int> deciding_;
};

void RolloutPolicy::Observe(EnvMemory& m, std::span<const DroneContext> env_ctx) const {
  ObserveEnvStep(env_ctx, env_, &m.posterior);
  if (env_ctx[0].episode_start) {
    m.found = 0;
    m.episode_seed = seed_ ^ (env_.rollout().seed() * 0x9E3779B97F4A7C15ULL) ^
                     uint64_t(env_ctx[0].reading->episode);
    m.rng.seed(m.episode_seed);
    return;
  }
  // A find shows as `localized` in the finders' readings (one per step counted).
  bool localized = false;
  for (const DroneContext& c : env_ctx) {
    localized |= c.reading->localized;
    if (!Decides(c)) continue;
    for (const SensorReading& p : c.peer_readings) localized |= p.localized;
  }
  if (localized) ++m.found;
}

void RolloutPolicy::Decide(EnvMemory& m, std::span<const DroneContext> env_ctx,
                           std::span<int> env_actions, Worker& w) const {
  Observe(m, env_ctx);
  const int n = int(env_ctx.size());
  w.base_actions.assign(size_t(n), 0);
  m.base->Act(1, n, env_ctx, w.base_actions);
  std::copy(w.base_actions.begin(), w.base_actions.end(), env_actions.begin());
  // Until a drone's moves are priced, its move is the only one with a cost.
  constexpr float kInf = std::numeric_limits<float>::infinity();
  m.move_costs.assign(size_t(n), {});
  for (int d = 0; d < n; ++d) {
    m.move_costs[size_t(d)].fill(kInf);
    if (env_actions[d] >= 0 && env_actions[d] < kNumActions)
      m.move_costs[size_t(d)][size_t(env_actions[d])] = 0.f;
  }
  const int left = env_.max_steps() - env_ctx[0].reading->step;
  if (left <= 0) return;
  // Simulated: every deciding drone (a plan_only peer too: it moves in the
  // plan). Improved: those up to the last one planning for itself.
  w.sim_to_real.clear();
  w.cells.clear();
  int last_own = -1;
  for (int d = 0; d < n; ++d) {
    if (!Decides(env_ctx[d])) continue;
    w.sim_to_real.push_back(d);
    w.cells.push_back(env_ctx[d].reading->position);
    if (!env_ctx[d].plan_only) last_own = d;
  }
  const bool sweeping = !env_.radio().enabled() && env_.targets() == 1 &&
                        env_.target_speed() == 0 && !m.posterior.HasRing();
  if (!sweeping && env_.rollout().sweep_only()) return;  // the base's moves stand
  const bool sweep = sweeping && env_.rollout().sweep_shortcut();
  const int targets = std::max(1, env_.targets() - m.found);
  // The drawn buildings: new ones at every decision (env.rollout.redraw_walls),
  // or one set per episode.
  const std::optional<uint64_t> buildings =
      env_.rollout().redraw_walls() ? std::nullopt : std::optional(SplitMix64(m.episode_seed));
  w.sim.Begin(env_, *m.base, m.posterior, w.cells, left, targets, sweep, m.rng, buildings);
  for (int d = 0; d <= last_own; ++d) {
    if (Decides(env_ctx[d]))
      env_actions[d] = BestMove(env_ctx, env_actions, d, w, &m.move_costs[size_t(d)]);
  }
}

int RolloutPolicy::BestMove(std::span<const DroneContext> env_ctx, std::span<int> env_actions,
                            int d, Worker& w, std::array<float, kNumActions>* costs_out) const {
  int safe[kNumActions], count = 0;
  for (int a = 0; a < kNumActions; ++a)
    if (MoveSafe(env_ctx, env_actions, d, a)) safe[count++] = a;
  const int base_move = env_actions[d];
  auto only = [&](int move) {
    costs_out->fill(std::numeric_limits<float>::infinity());
    (*costs_out)[size_t(move)] = 0.f;
    return move;
  };
  if (count == 0) return only(base_move);  // boxed in: the base's fallback stands
  if (count == 1) return only(safe[0]);
  w.sim.SetBuilding(*env_ctx[d].replica,
                    env_.rollout().diagnostic_true_walls() ? &env_ctx[d].privileged->grid : nullptr);
  auto costs = [&](int move, std::vector<double>* out) {
    w.first.clear();
    for (int r : w.sim_to_real) w.first.push_back(r == d ? move : env_actions[r]);
    w.sim.Costs(w.first, out);
  };
  costs(base_move, &w.base_cost);
  const int k_count = w.sim.placements();
  const proto::RolloutConfig& o = env_.rollout();
  int best = base_move;
  double best_gain = 0;
  // Each move's cost over the base move's, its gate included (-gain).
  double over_base[kNumActions];
  std::fill(over_base, over_base + kNumActions, std::numeric_limits<double>::infinity());
  over_base[base_move] = 0;
  for (int j = 0; j < count; ++j) {
    const int a = safe[j];
    if (a == base_move) continue;
    costs(a, &w.cost);
    // The paired difference placement by placement (common random numbers).
    double mean = 0, sq = 0;
    for (int k = 0; k < k_count; ++k) {
      const double diff = w.cost[size_t(k)] - w.base_cost[size_t(k)];
      mean += w.sim.weight(k) * diff;
      sq += w.sim.weight(k) * diff * diff;
    }
    const double se =
        w.sim.exact() ? 0 : std::sqrt(std::max(0.0, sq - mean * mean) / std::max(1, k_count - 1));
    const double gain = -(mean + o.switch_z() * se) - o.min_gain();
    over_base[a] = -gain;
    if (gain > best_gain + 1e-9) best = a, best_gain = gain;
  }
  for (int a = 0; a < kNumActions; ++a)
    (*costs_out)[size_t(a)] = float(std::max(0.0, over_base[a] - over_base[best]));
  (*costs_out)[size_t(best)] = 0.f;
  return best;
}

}  // namespace

std::string RolloutBaseName(const proto::EnvConfig& env) {
  if (!env.rollout().base().empty()) return env.rollout().base();
  const bool bayes = env.radio().enabled() || env.targets() > 1 || env.target_speed() > 0;
  return bayes ? "bayes" : "belief";
}

void SetRolloutBaseLoader(RolloutBaseLoader loader) { g_base_loader = loader; }

std::unique_ptr<Policy> MakeRolloutPolicy(const proto::EnvConfig& env, uint64_t seed) {
  return std::make_unique<RolloutPolicy>(env, seed);
}

}  // namespace uavloc
