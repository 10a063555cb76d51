// In-process rollout collection (contract in swarm_collector.h): drives the
// VecWorld and the map exchange; every per-drone step is DroneSteps'.
#include "agent/swarm_collector.h"

#include "common/config.h"

namespace uavloc {

SwarmCollector::SwarmCollector(const proto::Config& config, int envs, uint64_t world_seed)
    : config_(config),
      envs_(envs),
      drones_(config.topology().drones_per_world()),
      rows_(envs * drones_),
      obs_dim_(ObsDim(config)),
      world_(config.env(), envs, drones_, world_seed, MakeTrainSource(config.env(), world_seed)),
      steps_(config.learner(), rows_, obs_dim_, DroneMaskOf(config.env())) {
  views_.assign(size_t(rows_), DroneView(config.env(), NeighbourInputs(config)));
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
  for (int d = 0; d < drones_; ++d) views[d].OnReset(world_.Current(e, d), drones_, d);
  exchange_[e].Exchange(0, views, exchange_rng_[e]);
  for (int d = 0; d < drones_; ++d) steps_.Start(e * drones_ + d, views[d], world_.Current(e, d));
}

int64_t SwarmCollector::Collect(const nn::Network& net, std::mt19937_64& rng, Rollout* rollout,
                                CollectStats* stats) {
  if (steps_.state().h.rows() != rows_ && net.config().recurrent) ResetState(net.config());
  for (int t = 0; t < rollout->steps(); ++t) {
    steps_.Act(net, &rng, rollout, t);
    world_.Step(steps_.actions());
    steps_.ClearStep();
    for (int e = 0; e < envs_; ++e) {
      const bool done = world_.Final(e, 0).done;
      auto views = std::span(views_).subspan(size_t(e) * drones_, drones_);
      for (int d = 0; d < drones_; ++d) steps_.Reward(e * drones_ + d, views[d], world_.Final(e, d));
      if (!done) {
        exchange_[e].Exchange(world_.world(e).step(), views, exchange_rng_[e]);
        for (int d = 0; d < drones_; ++d)
          steps_.Continue(e * drones_ + d, views[d], world_.Final(e, d));
        continue;
      }
      // Episode over: record the final observation of time-limited rows for
      // bootstrapping, then start the next episode of this env.
      if (world_.Final(e, 0).truncated) {
        exchange_[e].Exchange(world_.Final(e, 0).step, views, exchange_rng_[e]);
        for (int d = 0; d < drones_; ++d)
          steps_.Final(e * drones_ + d, views[d], world_.Final(e, d));
      }
      double ret = 0;
      for (int d = 0; d < drones_; ++d) ret += steps_.raw_return(e * drones_ + d);
      stats->episodes++;
      stats->successes += world_.Final(e, 0).success;
      stats->return_sum += ret / drones_;
      stats->length_sum += world_.Final(e, 0).step;
      StartEpisode(e);
    }
    steps_.CloseStep(net, rollout, t);
  }
  steps_.FinishRollout(net, rollout);
  return int64_t(rollout->steps()) * envs_;
}

}  // namespace uavloc
