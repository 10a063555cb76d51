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
// The simulated building is the deciding drone's replica with unknown cells
// free: readings there reveal nothing a base searcher (unknown = passable)
// would plan differently with, so the replica itself need not be copied.
// Swarms: multiagent rollout (Bertsekas 2020, IEEE/CAA JAS 8(2)) — drones
// improve one at a time in id order, each fixing the moves already chosen for
// lower ids and the base moves of higher ids, so the work grows linearly with
// the swarm. Everything a drone's choice depends on is its replica and the
// readings in it, so a drone planning alone (DroneView, plan_only peers)
// recomputes the lower ids' choices and reaches the same joint move.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "agent/search/baselines.h"
#include "agent/search/goal_search.h"
#include "agent/search/target_posterior.h"
#include "common/map/shortest_path.h"
#include "common/sensing/signal.h"
#include "world/world.h"

namespace uavloc {
namespace {

// One env's memory: the base searcher fed every real reading (its clones
// start from it), the posterior placements are drawn from, targets found.
struct EnvMemory {
  std::unique_ptr<Policy> base;
  TargetPosterior posterior;
  std::mt19937_64 rng;
  int found = 0;
};

// Buffers of one worker thread.
struct Scratch {
  Scenario scenario;
  std::vector<int> sim_to_real;                 // simulated drone -> row of the env
  std::vector<std::vector<Cell>> placements;    // per sample: the unfound targets
  std::vector<double> placement_weight;         // its probability (they sum to 1)
  bool exact = false;                           // placements = every candidate
  std::vector<double> base_cost, cost;          // per sample: of the base move, of a move
  std::vector<std::vector<int>> dist;           // per sample x target: moves to localize it
  std::vector<int> base_actions, chosen, sim_actions, localizing;
  std::vector<DroneContext> sim_ctx;
  std::vector<double> weights;
  BfsScratch bfs;
  std::mt19937_64 noise;
  std::vector<int32_t> heard;  // SweepCost: per cell the step it is first heard, -1 not yet
  std::vector<float> extra;    // and the steps then still needed to reach it
};

class RolloutPolicy final : public Policy {
 public:
  RolloutPolicy(const proto::EnvConfig& env, uint64_t seed) : env_(env), seed_(seed) {
    const proto::RolloutConfig& o = env.rollout();
    base_name_ = o.base();
    if (base_name_.empty()) {
      const bool bayes = env.radio().enabled() || env.targets() > 1 || env.target_speed() > 0;
      base_name_ = bayes ? "bayes" : "belief";
    }
    if (base_name_ != "belief" && base_name_ != "bayes")
      throw std::invalid_argument("env.rollout.base: '" + base_name_ +
                                  "' cannot be simulated; expected belief or bayes (or empty)");
    if (o.samples() < 1 || o.samples() > 256)
      throw std::invalid_argument("env.rollout.samples: " + std::to_string(o.samples()) +
                                  " out of range 1..256");
    if (o.horizon() < 1 || o.horizon() > 10000)
      throw std::invalid_argument("env.rollout.horizon: " + std::to_string(o.horizon()) +
                                  " out of range 1..10000");
    if (!(o.cost_to_go_scale() >= 0) || !(o.crash_penalty() >= 0))
      throw std::invalid_argument("env.rollout.cost_to_go_scale and crash_penalty must be >= 0");
    if (o.threads() < 1 || o.threads() > 64)
      throw std::invalid_argument("env.rollout.threads: " + std::to_string(o.threads()) +
                                  " out of range 1..64");
    scratch_.resize(size_t(o.threads()));
  }
  std::string name() const override { return "rollout"; }

  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    while (int(memory_.size()) < envs) {
      memory_.push_back(std::make_unique<EnvMemory>());
      memory_.back()->base = MakeBaselinePolicy(base_name_, env_, seed_);
    }
    deciding_.clear();
    ForEachDecidingEnv(envs, drones, ctx, actions,
                       [&](int e, auto, auto) { deciding_.push_back(e); });
    auto work = [&](int worker) {
      for (size_t i = size_t(worker); i < deciding_.size(); i += scratch_.size()) {
        const int e = deciding_[i];
        Decide(e, ctx.subspan(size_t(e) * drones, drones),
               actions.subspan(size_t(e) * drones, drones), scratch_[size_t(worker)]);
      }
    };
    const int threads = int(std::min(scratch_.size(), deciding_.size()));
    std::vector<std::thread> pool;
    for (int w = 1; w < threads; ++w) pool.emplace_back(work, w);
    work(0);
    for (std::thread& t : pool) t.join();
  }

 private:
  void Observe(EnvMemory& m, std::span<const DroneContext> env_ctx);
  void DrawPlacements(EnvMemory& m, int targets, Scratch& s) const;
  void Decide(int e, std::span<const DroneContext> env_ctx, std::span<int> env_actions,
              Scratch& s);
  // Steps (plus penalties and cost-to-go) of the base searcher flying
  // s.chosen first, on placement `sample`.
  double Simulate(const EnvMemory& m, const MapReplica& replica, int sample, uint64_t noise_seed,
                  Scratch& s, World& world) const;
  // Expected steps over the posterior of the base flying s.chosen first in
  // `world` (where nothing is heard): each candidate cell costs the step a
  // drone first hears it (or localizes it) plus its Chebyshev distance then,
  // less one; one not heard within the horizon the horizon plus
  // cost_to_go_scale x its BFS distance from the nearest drone at the end.
  double SweepCost(const EnvMemory& m, const MapReplica& replica, Scratch& s, World& world) const;

  proto::EnvConfig env_;
  uint64_t seed_;
  std::string base_name_;
  std::vector<std::unique_ptr<EnvMemory>> memory_;
  std::vector<Scratch> scratch_;
  std::vector<int> deciding_;
};

void RolloutPolicy::Observe(EnvMemory& m, std::span<const DroneContext> env_ctx) {
  const SensorReading& first = *env_ctx[0].reading;
  if (env_ctx[0].episode_start) {
    m.posterior.Reset(first.map_rows, first.map_cols, env_);
    m.found = 0;
    m.rng.seed(seed_ ^ (env_.rollout().seed() * 0x9E3779B97F4A7C15ULL) ^ uint64_t(first.episode));
  } else {
    m.posterior.Predict();
  }
  for (const DroneContext& c : env_ctx)
    if (Decides(c) && !c.plan_only) m.posterior.SyncMap(*c.replica);
  bool localized = false;
  for (const DroneContext& c : env_ctx) {
    localized |= c.reading->localized;
    if (!Decides(c)) continue;
    for (const SensorReading& p : c.peer_readings) m.posterior.Add(p), localized |= p.localized;
    if (!c.plan_only) m.posterior.Add(*c.reading);
  }
  if (localized && !env_ctx[0].episode_start) ++m.found;
}

void RolloutPolicy::DrawPlacements(EnvMemory& m, int targets, Scratch& s) const {
  const TargetPosterior& post = m.posterior;
  const int n = post.rows() * post.cols();
  s.weights.resize(size_t(n));
  double total = 0;
  for (int i = 0; i < n; ++i) s.weights[size_t(i)] = total += post.P(i);
  const int samples = env_.rollout().samples();
  // Few cells left (the ideal signal's candidates): each of them once,
  // weighted by its probability — the exact expectation instead of a sample.
  if (targets == 1 && post.CountsViolations() && post.TopCount() <= samples) {
    s.placements.clear();
    s.placement_weight.clear();
    double top = 0;
    for (int i = 0; i < n; ++i) {
      if (!post.IsTop(i)) continue;
      s.placements.push_back({{i / post.cols(), i % post.cols()}});
      s.placement_weight.push_back(post.P(i));
      top += post.P(i);
    }
    for (double& w : s.placement_weight) w /= top;
    s.exact = true;
    return;
  }
  s.placements.assign(size_t(samples), {});
  s.placement_weight.assign(size_t(samples), 1.0 / samples);
  s.exact = false;
  for (auto& place : s.placements) {
    for (int t = 0; t < targets; ++t) {
      for (int tries = 0; tries < 64; ++tries) {
        const double u = std::uniform_real_distribution<double>(0, total)(m.rng);
        const int i = int(std::upper_bound(s.weights.begin(), s.weights.end(), u) -
                          s.weights.begin());
        const Cell c{std::min(i, n - 1) / post.cols(), std::min(i, n - 1) % post.cols()};
        if (std::find(place.begin(), place.end(), c) == place.end()) {
          place.push_back(c);
          break;
        }
      }
    }
  }
}

void RolloutPolicy::Decide(int e, std::span<const DroneContext> env_ctx,
                           std::span<int> env_actions, Scratch& s) {
  EnvMemory& m = *memory_[size_t(e)];
  Observe(m, env_ctx);
  const int n = int(env_ctx.size());
  s.base_actions.assign(size_t(n), 0);
  m.base->Act(1, n, env_ctx, s.base_actions);
  std::copy(s.base_actions.begin(), s.base_actions.end(), env_actions.begin());
  const SensorReading& first = *env_ctx[0].reading;
  const int left = env_.max_steps() - first.step;
  const int targets = std::max(1, env_.targets() - m.found);
  if (left <= 0) return;
  // Drones simulated: every one deciding (a plan_only peer too: it moves in
  // the plan). Improved: those up to the last one planning for itself.
  s.sim_to_real.clear();
  int last_own = -1;
  for (int d = 0; d < n; ++d) {
    if (!Decides(env_ctx[d])) continue;
    s.sim_to_real.push_back(d);
    if (!env_ctx[d].plan_only) last_own = d;
  }
  // Sweeping on DESIGN's signal (one fixed target, nothing heard yet): the
  // base flies the same path whatever the target until it hears it, so one
  // simulation per move in a building where nothing is heard gives, for every
  // candidate cell at once, when the swarm would first hear it — the exact
  // expectation over the posterior (SweepCost). Else placements are simulated.
  const bool sweep = !env_.radio().enabled() && env_.targets() == 1 &&
                     env_.target_speed() == 0 && !m.posterior.HasRing();
  proto::EnvConfig sim_env = env_;
  sim_env.set_max_steps(std::min(sweep ? env_.rollout().sweep_horizon() : env_.rollout().horizon(),
                                 left));
  sim_env.set_targets(targets);
  if (sweep) {  // nothing is heard, nothing localized
    sim_env.mutable_signal()->set_weak_radius(1e-3f);
    sim_env.mutable_signal()->set_noise_std(0);
    sim_env.mutable_detection()->set_near_range(-1);
    sim_env.mutable_detection()->set_los_range(-1);
  }
  World world(sim_env);
  if (sweep) {
    s.placements.assign(1, {});
    s.placement_weight.assign(1, 1.0);
    s.exact = true;
  } else {
    DrawPlacements(m, targets, s);
  }
  const uint64_t noise_seed = m.rng();
  const int samples = int(s.placements.size());
  for (int d = 0; d <= last_own; ++d) {
    if (!Decides(env_ctx[d])) continue;
    int safe[kNumActions], count = 0;
    for (int a = 0; a < kNumActions; ++a)
      if (MoveSafe(env_ctx, env_actions, d, a)) safe[count++] = a;
    if (count == 0) continue;  // the base's fallback stands
    if (count == 1) {
      env_actions[d] = safe[0];
      continue;
    }
    // The simulated building (this drone's replica, unknown = free) and each
    // placement's distance field for the cost-to-go.
    const MapReplica& replica = *env_ctx[d].replica;
    Grid& grid = s.scenario.grid;
    grid = Grid(replica.rows(), replica.cols());
    for (int i = 0; i < grid.size(); ++i)
      if (replica.StateAt(i) == kObstacle) grid.SetObstacle(grid.CellAt(i), true);
    s.dist.assign(size_t(samples) * targets, {});
    for (int k = 0; k < samples && !sweep; ++k) {
      for (int t = 0; t < int(s.placements[size_t(k)].size()); ++t) {
        LocalizingCells(grid, s.placements[size_t(k)][size_t(t)], env_.detection(), &s.localizing);
        std::vector<Cell> sources;
        for (int i : s.localizing) sources.push_back(grid.CellAt(i));
        BfsDistances(grid, sources, &s.bfs);
        s.dist[size_t(k) * targets + t] = s.bfs.dist;
      }
    }
    s.scenario.starts.clear();
    for (int r : s.sim_to_real) s.scenario.starts.push_back(env_ctx[r].reading->position);
    // The base move's cost per placement, then every other safe move's; a
    // move replaces the base move only when the paired difference (common
    // random numbers) is below zero by switch_z standard errors — else the
    // noise of a few placements, not the move, would pick the winner.
    const int base_move = env_actions[d];
    s.chosen.assign(env_actions.begin(), env_actions.end());
    s.base_cost.resize(size_t(samples));
    s.cost.resize(size_t(samples));
    for (int k = 0; k < samples; ++k)
      s.base_cost[size_t(k)] = sweep ? SweepCost(m, replica, s, world)
                                     : Simulate(m, replica, k, noise_seed + uint64_t(k), s, world);
    int best = base_move;
    double best_gain = 0;
    for (int j = 0; j < count; ++j) {
      const int a = safe[j];
      if (a == base_move) continue;
      s.chosen[size_t(d)] = a;
      double mean = 0, sq = 0;
      for (int k = 0; k < samples; ++k) {
        const double cost = sweep ? SweepCost(m, replica, s, world)
                                  : Simulate(m, replica, k, noise_seed + uint64_t(k), s, world);
        const double diff = cost - s.base_cost[size_t(k)];
        mean += s.placement_weight[size_t(k)] * diff;
        sq += s.placement_weight[size_t(k)] * diff * diff;
      }
      const double se =
          s.exact ? 0 : std::sqrt(std::max(0.0, sq - mean * mean) / std::max(1, samples - 1));
      const double gain = -(mean + env_.rollout().switch_z() * se);
      if (gain > best_gain + 1e-9) best = a, best_gain = gain;
    }
    s.chosen[size_t(d)] = base_move;
    env_actions[d] = best;
  }
}

double RolloutPolicy::Simulate(const EnvMemory& m, const MapReplica& replica, int sample,
                               uint64_t noise_seed, Scratch& s, World& world) const {
  const std::vector<Cell>& place = s.placements[size_t(sample)];
  if (place.empty()) return 0;
  s.scenario.target = place[0];
  s.scenario.extra_targets.assign(place.begin() + 1, place.end());
  const int drones = int(s.sim_to_real.size());
  s.noise.seed(noise_seed);
  world.SetRng(&s.noise);
  world.Reset(s.scenario, drones, 0);
  s.sim_actions.resize(size_t(drones));
  for (int k = 0; k < drones; ++k) s.sim_actions[size_t(k)] = s.chosen[size_t(s.sim_to_real[k])];
  std::unique_ptr<Policy> base = m.base->Clone();
  world.Step(s.sim_actions);
  s.sim_ctx.resize(size_t(drones));
  while (!world.done()) {
    for (int k = 0; k < drones; ++k)
      s.sim_ctx[size_t(k)] = {&world.readings()[size_t(k)], &replica, {}, false, nullptr, {}, {}};
    base->Act(1, drones, s.sim_ctx, s.sim_actions);
    world.Step(s.sim_actions);
  }
  const proto::RolloutConfig& o = env_.rollout();
  double cost = world.step() + o.crash_penalty() * world.crashes();
  if (world.success()) return cost;
  // Truncated (or every drone crashed): the steps the nearest drone still
  // needs to each unfound target, the farthest of those.
  const int targets = int(place.size());
  double to_go = -1;
  for (int t = 0; t < targets; ++t) {
    if (world.found_step()[size_t(t)] >= 0) continue;
    const std::vector<int>& dist = s.dist[size_t(sample) * targets + t];
    const Cell now = world.target_cells()[size_t(t)];
    int nearest = -1;
    for (int k = 0; k < drones; ++k) {
      if (!world.active()[size_t(k)]) continue;
      const Cell p = world.positions()[size_t(k)];
      // A moving target has left its placement: Chebyshev distance to where it is.
      const int moves = env_.target_speed() > 0
                            ? std::max(std::abs(p.row - now.row), std::abs(p.col - now.col))
                            : dist[size_t(s.scenario.grid.Index(p))];
      if (moves >= 0 && (nearest < 0 || moves < nearest)) nearest = moves;
    }
    if (nearest < 0) return cost + env_.max_steps();  // nobody can reach it
    to_go = std::max(to_go, double(nearest));
  }
  return cost + o.cost_to_go_scale() * std::max(0.0, to_go);
}

double RolloutPolicy::SweepCost(const EnvMemory& m, const MapReplica& replica, Scratch& s,
                                World& world) const {
  const TargetPosterior& post = m.posterior;
  const Grid& grid = s.scenario.grid;
  const int n = grid.size(), drones = int(s.sim_to_real.size());
  // Nothing to hear: the target sits on a known wall (or where a drone is).
  s.scenario.target = s.scenario.starts[0];
  for (int i = 0; i < n; ++i)
    if (grid.raw()[size_t(i)]) s.scenario.target = grid.CellAt(i);
  s.scenario.extra_targets.clear();
  s.heard.assign(size_t(n), -1);
  s.extra.assign(size_t(n), 0.f);
  int unheard = 0;  // candidate cells not heard yet: the simulation stops at 0
  for (int i = 0; i < n; ++i) unheard += post.P(i) > 0;
  const double weak = env_.signal().weak_radius();
  const int box = int(std::ceil(std::max<double>(weak, env_.detection().los_range())));
  auto listen = [&](int step) {
    for (int k = 0; k < drones; ++k) {
      if (!world.active()[size_t(k)]) continue;
      const Cell p = world.positions()[size_t(k)];
      for (int r = std::max(0, p.row - box); r <= std::min(grid.rows() - 1, p.row + box); ++r) {
        for (int c = std::max(0, p.col - box); c <= std::min(grid.cols() - 1, p.col + box); ++c) {
          const int i = r * grid.cols() + c;
          if (s.heard[size_t(i)] >= 0 || post.P(i) <= 0) continue;
          const Cell cell{r, c};
          const double d = Distance(p, cell);
          if (d <= env_.detection().los_range() && Localizes(grid, p, cell, env_.detection())) {
            s.heard[size_t(i)] = step;
            --unheard;
          } else if (d < weak) {
            s.heard[size_t(i)] = step;
            s.extra[size_t(i)] = float(std::max(0, std::max(std::abs(r - p.row),
                                                            std::abs(c - p.col)) - 1));
            --unheard;
          }
        }
      }
    }
  };
  world.SetRng(nullptr);
  world.Reset(s.scenario, drones, 0);
  s.sim_actions.resize(size_t(drones));
  for (int k = 0; k < drones; ++k) s.sim_actions[size_t(k)] = s.chosen[size_t(s.sim_to_real[k])];
  std::unique_ptr<Policy> base = m.base->Clone();
  world.Step(s.sim_actions);
  listen(world.step());
  s.sim_ctx.resize(size_t(drones));
  while (!world.done() && unheard > 0) {
    for (int k = 0; k < drones; ++k)
      s.sim_ctx[size_t(k)] = {&world.readings()[size_t(k)], &replica, {}, false, nullptr, {}, {}};
    base->Act(1, drones, s.sim_ctx, s.sim_actions);
    world.Step(s.sim_actions);
    listen(world.step());
  }
  // Cells not heard: from where the drones ended.
  std::vector<Cell> ends;
  for (int k = 0; k < drones; ++k)
    if (world.active()[size_t(k)]) ends.push_back(world.positions()[size_t(k)]);
  BfsDistances(grid, ends, &s.bfs);
  const proto::RolloutConfig& o = env_.rollout();
  double cost = 0, mass = 0;
  for (int i = 0; i < n; ++i) {
    const double p = post.P(i);
    if (p <= 0) continue;
    mass += p;
    if (s.heard[size_t(i)] >= 0) {
      cost += p * (s.heard[size_t(i)] + s.extra[size_t(i)]);
    } else {
      const int dist = ends.empty() ? -1 : s.bfs.dist[size_t(i)];
      cost += p * (world.step() + (dist >= 0 ? o.cost_to_go_scale() * dist : env_.max_steps()));
    }
  }
  return (mass > 0 ? cost / mass : 0) + o.crash_penalty() * world.crashes();
}

}  // namespace

std::unique_ptr<Policy> MakeRolloutPolicy(const proto::EnvConfig& env, uint64_t seed) {
  return std::make_unique<RolloutPolicy>(env, seed);
}

}  // namespace uavloc
