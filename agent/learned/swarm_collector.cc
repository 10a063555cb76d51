// In-process rollout collection (contract in swarm_collector.h): drives the
// VecWorld and the map exchange; every per-drone step is DroneSteps'.
#include "agent/learned/swarm_collector.h"

#include <algorithm>

#include "common/config.h"

namespace uavloc {
namespace {
constexpr int kEnvsPerTask = 4;
}  // namespace

SwarmCollector::SwarmCollector(const proto::Config& config, int envs, uint64_t world_seed,
                               ThreadPool* pool)
    : pool_(pool),
      config_(config),
      envs_(envs),
      drones_(config.topology().drones_per_world()),
      rows_(envs * drones_),
      obs_dim_(ObsDim(config)),
      world_(config.env(), envs, drones_, world_seed, MakeTrainSource(config.env(), world_seed)),
      steps_(config.learner(), rows_, obs_dim_, DroneMaskOf(config.env()), pool) {
  DroneView view(config.env(), NeighbourInputs(config));
  view.SetTeacher(config.learner().imitation_teacher());
  views_.assign(size_t(rows_), view);  // copies remake their searchers
  exchange_.reserve(size_t(envs));
  for (int e = 0; e < envs; ++e) {
    exchange_.emplace_back(config.env(), drones_);
    exchange_rng_.emplace_back(world_seed * 7919 + uint64_t(e));
  }
  world_.ResetAll();
  for (int e = 0; e < envs; ++e) StartEpisode(e);
}

void SwarmCollector::ResetState(const nn::NetConfig& net) { steps_.ResetState(net); }

void SwarmCollector::StartEpisode(int e) {
  auto views = std::span(views_).subspan(size_t(e) * drones_, drones_);
  for (int d = 0; d < drones_; ++d) {
    views[d].OnReset(world_.Current(e, d), drones_, d);
    if (config_.env().floor_plan()) views[d].replica().SeedWalls(world_.world(e).scenario().grid);
    if (PrivilegedTeacher(config_)) views[d].SetTeacherBuilding(world_.world(e).scenario().grid);
  }
  exchange_[e].Exchange(0, views, exchange_rng_[e]);
  for (int d = 0; d < drones_; ++d) steps_.Start(e * drones_ + d, views[d], world_.Current(e, d));
}

// One env's world step, and while its episode goes on, its drones' rewards,
// map exchange and next observations: rows e * drones + d only, so distinct
// envs run concurrently.
void SwarmCollector::StepEnv(int e) {
  world_.StepEnv(e, steps_.actions());
  auto views = std::span(views_).subspan(size_t(e) * drones_, drones_);
  for (int d = 0; d < drones_; ++d) steps_.Reward(e * drones_ + d, views[d], world_.Final(e, d));
  if (world_.Final(e, 0).done) return;  // EndEpisode, after the reset
  exchange_[e].Exchange(world_.world(e).step(), views, exchange_rng_[e]);
  for (int d = 0; d < drones_; ++d) steps_.Continue(e * drones_ + d, views[d], world_.Final(e, d));
}

// Episode over: record the final observation of time-limited rows for
// bootstrapping, count the episode, then start the env's next one.
void SwarmCollector::EndEpisode(int e, CollectStats* stats) {
  auto views = std::span(views_).subspan(size_t(e) * drones_, drones_);
  if (world_.Final(e, 0).truncated) {
    exchange_[e].Exchange(world_.Final(e, 0).step, views, exchange_rng_[e]);
    for (int d = 0; d < drones_; ++d) steps_.Final(e * drones_ + d, views[d], world_.Final(e, d));
  }
  double ret = 0;
  for (int d = 0; d < drones_; ++d) ret += steps_.raw_return(e * drones_ + d);
  stats->episodes++;
  stats->successes += world_.Final(e, 0).success;
  stats->return_sum += ret / drones_;
  stats->length_sum += world_.Final(e, 0).step;
  StartEpisode(e);
}

int64_t SwarmCollector::Collect(const nn::Network& net, std::mt19937_64& rng, Rollout* rollout,
                                CollectStats* stats) {
  if (steps_.state().h.rows() != rows_ && net.config().recurrent) ResetState(net.config());
  for (int t = 0; t < rollout->steps(); ++t) {
    steps_.Act(net, &rng, rollout, t);
    steps_.ClearStep();
    // Blocks of kEnvsPerTask consecutive envs: a thread writes whole runs of
    // DroneSteps' per-row arrays (no cache line bounced per env), and there
    // are still enough blocks to even out envs of different cost.
    const int tasks = (envs_ + kEnvsPerTask - 1) / kEnvsPerTask;
    ParallelFor(pool_, tasks, [&](int b) {
      for (int e = b * kEnvsPerTask; e < std::min(envs_, (b + 1) * kEnvsPerTask); ++e) StepEnv(e);
    });
    // Episodes are rare (one per env in ~100 steps): resetting and restarting
    // them in env order keeps the shared scenario source single-threaded.
    world_.ResetDone();
    for (const EpisodeSummary& s : world_.finished()) EndEpisode(s.env, stats);
    steps_.CloseStep(net, rollout, t);
  }
  steps_.FinishRollout(net, rollout);
  return int64_t(rollout->steps()) * envs_;
}

}  // namespace uavloc
