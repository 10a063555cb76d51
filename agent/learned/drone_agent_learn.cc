// One drone's agent (contract in drone_agent.h): closing a tick into the
// rollout (reward scaling, bootstrap values, GAE at the end of the rollout),
// acting, and the PPO gradient of one minibatch. The maths is DroneSteps' and
// MinibatchGradient's (agent/learned/drone_steps.h), shared with SwarmCollector and
// PpoTrainer::Update; what is here is the agent's own part: when it records
// (rollouts aligned on ticks kT) and the statistics its gradients carry.
#include <algorithm>
#include <cmath>

#include "agent/learned/drone_agent.h"

namespace uavloc {

void DroneAgent::FinishTick() {
  if (mode_ != AgentMode::kTrain || acted_step_ < 0) return;
  const int s = acted_step_;
  drone_steps_.CloseStep(net_, rollout_.get(), s);
  const uint8_t* valid = rollout_->valid(s);
  const std::span<const float> reward = drone_steps_.reward();
  for (int e = 0; e < envs_; ++e)
    if (valid[e]) rollout_reward_sum_ += reward[size_t(e)], rollout_reward_n_ += 1;
  if (s != steps_ - 1) return;
  drone_steps_.FinishRollout(net_, rollout_.get());
  explained_variance_ = rollout_->ExplainedVariance();
  rollout_ready_ = true;
  acted_step_ = -1;
}

// ---------------------------------------------------------------- acting
const bus::ActionMsg& DroneAgent::Act() {
  if (phase_ >= 0 || rollout_ready_ || tick_ < 0 || tick_ == acted_tick_) return action_;
  const bool train = mode_ == AgentMode::kTrain;
  int s = -1;
  if (train) {
    // Rollouts cover ticks [kT, (k+1)T), aligned across the agents of a world.
    if (!collecting_ && tick_ % steps_ == 0) collecting_ = true;
    if (collecting_) s = int(tick_ % steps_);
    if (s == 0) {
      rollout_episodes_ = 0, rollout_reward_sum_ = rollout_reward_n_ = 0;
      update_env_steps_ = weights_env_steps_;  // weights change only between rollouts
    }
  }
  // Train mode samples at every tick, recorded or not, as the in-process
  // collector does: the draws from rng_ stay in the same order.
  drone_steps_.Act(net_, train ? &rng_ : nullptr, rollout_.get(), s);
  const std::vector<int>& actions = drone_steps_.actions();
  for (int e = 0; e < envs_; ++e) action_.actions[size_t(e)] = uint8_t(actions[size_t(e)]);
  action_.tick = tick_;
  acted_tick_ = tick_;
  acted_step_ = s;
  return action_;
}

// ---------------------------------------------------------------- update
void DroneAgent::RedoGradient(int k, bus::GradientMsg* out) {
  rng_ = rng_before_gradient_;
  ComputeGradient(k, out);
}

void DroneAgent::ComputeGradient(int k, bus::GradientMsg* out) {
  rng_before_gradient_ = rng_;
  const auto& L = config_.learner();
  out->grad.resize(size_t(net_.num_params()));
  // The imitation coefficient from the env steps before this update, the
  // same in every round and equal to the in-process trainer's.
  const nn::PpoHyper hyper = UpdateHyper(config_, update_env_steps_);
  // No pool: the parts run in turn, the floats are those of in-process training.
  const nn::LossStats s =
      MinibatchGradient(net_, *rollout_, L, hyper, k, rng_, &scratch_, out->grad.data());
  double norm = 0;
  for (float g : out->grad) norm += double(g) * g;
  out->samples = std::max(1, s.n_valid);
  out->stats.policy_loss = float(s.policy_loss);
  out->stats.value_loss = float(s.value_loss);
  out->stats.entropy = float(s.entropy);
  out->stats.approx_kl = float(s.approx_kl);
  out->stats.clip_fraction = float(s.clip_fraction);
  out->stats.explained_variance = float(explained_variance_);
  out->stats.grad_norm = float(std::sqrt(norm));
  out->stats.mean_reward =
      rollout_reward_n_ > 0 ? float(rollout_reward_sum_ / rollout_reward_n_) : 0.f;
  out->stats.episodes = rollout_episodes_;
  out->stats.imitation_loss = float(s.imitation_loss);
  out->stats.teacher_agreement = float(s.teacher_agreement);
  out->stats.labelled = s.n_labelled;
}

}  // namespace uavloc
