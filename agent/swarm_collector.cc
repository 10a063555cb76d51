#include "agent/swarm_collector.h"

#include <cmath>

#include "agent/sample_action.h"
#include "common/config.h"

namespace uavloc {

SwarmCollector::SwarmCollector(const proto::Config& config, int envs, uint64_t world_seed)
    : config_(config),
      envs_(envs),
      drones_(config.topology().drones_per_world()),
      rows_(envs * drones_),
      obs_dim_(ObsDim(config)),
      world_(config.env(), envs, drones_, world_seed, MakeTrainSource(config.env(), world_seed)),
      scaler_(rows_, config.learner().gamma()) {
  views_.assign(size_t(rows_), DroneView(config.env(), NeighbourInputs(config)));
  exchange_.reserve(size_t(envs));
  for (int e = 0; e < envs; ++e) {
    exchange_.emplace_back(config.env(), drones_);
    exchange_rng_.emplace_back(world_seed * 7919 + uint64_t(e));
  }
  obs_.assign(size_t(rows_) * obs_dim_, 0.f);
  final_obs_.assign(size_t(rows_) * obs_dim_, 0.f);
  start_.assign(size_t(rows_), 1);
  valid_.assign(size_t(rows_), 1);
  actions_.assign(size_t(rows_), 0);
  reward_.assign(size_t(rows_), 0.f);
  raw_return_.assign(size_t(rows_), 0.f);
  world_.ResetAll();
  for (int e = 0; e < envs; ++e) StartEpisode(e);
}

void SwarmCollector::ResetState(const nn::NetConfig& net) {
  state_.Resize(net, rows_);
  state_.SetZero();
}

void SwarmCollector::StartEpisode(int e) {
  auto views = std::span(views_).subspan(size_t(e) * drones_, drones_);
  for (int d = 0; d < drones_; ++d) views[d].OnReset(world_.Current(e, d), drones_, d);
  exchange_[e].Exchange(0, views, exchange_rng_[e]);
  for (int d = 0; d < drones_; ++d) {
    const int r = e * drones_ + d;
    views[d].Observe(world_.Current(e, d), std::span(obs_).subspan(size_t(r) * obs_dim_, obs_dim_));
    start_[r] = 1;
    valid_[r] = 1;
    raw_return_[r] = 0.f;
    scaler_.EndEpisode(r);
  }
}

float SwarmCollector::SampleAction(const float* logits, std::mt19937_64& rng, int* action) const {
  return SampleCategorical(logits, rng, action);
}

int64_t SwarmCollector::Collect(const nn::Network& net, std::mt19937_64& rng, Rollout* rollout,
                                CollectStats* stats) {
  if (state_.h.rows() != rows_ && net.config().recurrent) ResetState(net.config());
  const float gamma = config_.learner().gamma();
  const bool scale = config_.learner().scale_reward();
  for (int t = 0; t < rollout->steps(); ++t) {
    state_.ResetRows(start_);
    rollout->StoreInputs(t, state_, obs_, start_, valid_);
    net.StepRows(obs_.data(), rows_, &state_, &logits_, &values_);
    for (int r = 0; r < rows_; ++r) {
      // logits_ is column-major rows x 8: gather the row.
      float l[kNumActions];
      for (int k = 0; k < kNumActions; ++k) l[k] = logits_(r, k);
      const float logp = valid_[r] ? SampleAction(l, rng, &actions_[r]) : 0.f;
      if (!valid_[r]) actions_[r] = 0;
      rollout->StoreAction(t, r, actions_[r], logp, values_[r]);
    }
    world_.Step(actions_);

    uint8_t* terminal = rollout->terminal(t);
    uint8_t* truncated = rollout->truncated(t);
    for (int e = 0; e < envs_; ++e) {
      const bool done = world_.Final(e, 0).done;
      for (int d = 0; d < drones_; ++d) {
        const int r = e * drones_ + d;
        terminal[r] = truncated[r] = 0;
        reward_[r] = 0.f;
        if (!valid_[r]) continue;
        const SensorReading& f = world_.Final(e, d);
        reward_[r] = views_[r].OnStep(f);
        raw_return_[r] += reward_[r];
        // The drone's episode ends for real on a crash or on the swarm's
        // success / extinction; a time limit is bootstrapped instead.
        terminal[r] = f.crashed || (f.done && !f.truncated);
        truncated[r] = !terminal[r] && f.truncated;
      }
      auto views = std::span(views_).subspan(size_t(e) * drones_, drones_);
      if (!done) {
        exchange_[e].Exchange(world_.world(e).step(), views, exchange_rng_[e]);
        for (int d = 0; d < drones_; ++d) {
          const int r = e * drones_ + d;
          views[d].Observe(world_.Final(e, d), std::span(obs_).subspan(size_t(r) * obs_dim_, obs_dim_));
          start_[r] = 0;
          valid_[r] = world_.Final(e, d).active;
        }
        continue;
      }
      // Episode over: record the final observation of time-limited rows for
      // bootstrapping, then start the next episode of this env.
      if (world_.Final(e, 0).truncated) {
        exchange_[e].Exchange(world_.Final(e, 0).step, views, exchange_rng_[e]);
        for (int d = 0; d < drones_; ++d) {
          const int r = e * drones_ + d;
          views[d].Observe(world_.Final(e, d),
                           std::span(final_obs_).subspan(size_t(r) * obs_dim_, obs_dim_));
        }
      }
      double ret = 0;
      for (int d = 0; d < drones_; ++d) ret += raw_return_[e * drones_ + d];
      stats->episodes++;
      stats->successes += world_.Final(e, 0).success;
      stats->return_sum += ret / drones_;
      stats->length_sum += world_.Final(e, 0).step;
      StartEpisode(e);
    }
    // Scale rewards by the running std of discounted returns (before the
    // per-row return of finished episodes restarts at the next step).
    if (scale) scaler_.Observe(reward_.data(), rollout->valid(t));
    for (int r = 0; r < rows_; ++r) {
      rollout->reward(t)[r] = scale ? scaler_.Scale(reward_[r]) : reward_[r];
      if (terminal[r] || truncated[r]) scaler_.EndEpisode(r);
    }
    // V(final observation) of truncated rows, with the post-step hidden state.
    int n_boot = 0;
    for (int r = 0; r < rows_; ++r) n_boot += truncated[r];
    if (n_boot > 0) {
      boot_obs_.resize(n_boot, obs_dim_);
      boot_state_.Resize(net.config(), n_boot);
      for (int r = 0, i = 0; r < rows_; ++r) {
        if (!truncated[r]) continue;
        for (int k = 0; k < obs_dim_; ++k) boot_obs_(i, k) = final_obs_[size_t(r) * obs_dim_ + k];
        if (net.config().recurrent) {
          boot_state_.h.row(i) = state_.h.row(r);
          boot_state_.c.row(i) = state_.c.row(r);
          if (net.config().separate_critic_lstm) {
            boot_state_.critic_h.row(i) = state_.critic_h.row(r);
            boot_state_.critic_c.row(i) = state_.critic_c.row(r);
          }
        }
        ++i;
      }
      net.Step(boot_obs_, &boot_state_, &boot_logits_, &boot_values_, &boot_ws_);
      for (int r = 0, i = 0; r < rows_; ++r)
        if (truncated[r]) rollout->bootstrap_value(t)[r] = boot_values_[i++];
    }
  }
  // V of the observation after the rollout, without advancing the real state.
  boot_state_ = state_;
  boot_state_.ResetRows(start_);
  boot_obs_ = Eigen::Map<const nn::RowMajorMatX<float>>(obs_.data(), rows_, obs_dim_);
  net.Step(boot_obs_, &boot_state_, &boot_logits_, &boot_values_, &boot_ws_);
  rollout->ComputeAdvantages(boot_values_.data(), gamma, config_.learner().gae_lambda());
  return int64_t(rollout->steps()) * envs_;
}

}  // namespace uavloc
