// One drone's agent (contract in drone_agent.h): closing a tick into the
// rollout (reward scaling, bootstrap values, GAE at the end of the rollout),
// acting, and the PPO gradient of one minibatch — as SwarmCollector and
// PpoTrainer::Update do for the rows of one drone.
#include <algorithm>
#include <cmath>

#include "agent/drone_agent.h"
#include "agent/sample_action.h"

namespace uavloc {
namespace {

// Explained variance of the value predictions over the valid samples
// (as trainer/ppo_trainer.cc computes it for its logs).
double ExplainedVariance(Rollout& r) {
  const int64_t n_total = int64_t(r.steps()) * r.rows();
  const float* values = r.value(0);
  const uint8_t* valid = r.valid(0);
  double n = 0, sy = 0, syy = 0, sd = 0, sdd = 0;
  for (int64_t i = 0; i < n_total; ++i) {
    if (!valid[i]) continue;
    const double y = r.returns()[size_t(i)], d = y - values[i];
    n += 1, sy += y, syy += y * y, sd += d, sdd += d * d;
  }
  if (n < 2) return 0;
  const double var_y = syy / n - (sy / n) * (sy / n), var_d = sdd / n - (sd / n) * (sd / n);
  return var_y > 1e-12 ? 1.0 - var_d / var_y : 0.0;
}

}  // namespace

void DroneAgent::FinishTick() {
  if (mode_ != AgentMode::kTrain || acted_step_ < 0) return;
  const int s = acted_step_;
  const bool scale = config_.learner().scale_reward();
  // Scale rewards by the running std of discounted returns, then restart the
  // returns of rows whose episode ended (SwarmCollector's order).
  if (scale) scaler_.Observe(reward_.data(), rollout_->valid(s));
  const uint8_t* valid = rollout_->valid(s);
  for (int e = 0; e < envs_; ++e) {
    rollout_->reward(s)[e] = scale ? scaler_.Scale(reward_[e]) : reward_[e];
    if (terminal_[e] || truncated_[e]) scaler_.EndEpisode(e);
    rollout_->terminal(s)[e] = terminal_[e];
    rollout_->truncated(s)[e] = truncated_[e];
    if (valid[e]) rollout_reward_sum_ += reward_[e], rollout_reward_n_ += 1;
  }
  Bootstrap();
  if (s != steps_ - 1) return;
  // V of the observation after the rollout, without advancing the real state.
  boot_state_ = state_;
  boot_state_.ResetRows(start_);
  boot_obs_ = Eigen::Map<const nn::RowMajorMatX<float>>(obs_.data(), envs_, obs_dim_);
  net_.Step(boot_obs_, &boot_state_, &boot_logits_, &boot_values_, &boot_ws_);
  rollout_->ComputeAdvantages(boot_values_.data(), config_.learner().gamma(),
                              config_.learner().gae_lambda());
  explained_variance_ = ExplainedVariance(*rollout_);
  rollout_ready_ = true;
  acted_step_ = -1;
}

// V(final observation) of time-limited rows, with the post-step hidden state.
void DroneAgent::Bootstrap() {
  int n_boot = 0;
  for (int e = 0; e < envs_; ++e) n_boot += truncated_[e];
  if (n_boot == 0) return;
  const nn::NetConfig& nc = net_.config();
  boot_obs_.resize(n_boot, obs_dim_);
  boot_state_.Resize(nc, n_boot);
  for (int e = 0, i = 0; e < envs_; ++e) {
    if (!truncated_[e]) continue;
    for (int k = 0; k < obs_dim_; ++k) boot_obs_(i, k) = final_obs_[size_t(e) * obs_dim_ + k];
    if (nc.recurrent) {
      boot_state_.h.row(i) = state_.h.row(e);
      boot_state_.c.row(i) = state_.c.row(e);
      if (nc.separate_critic_lstm) {
        boot_state_.critic_h.row(i) = state_.critic_h.row(e);
        boot_state_.critic_c.row(i) = state_.critic_c.row(e);
      }
    }
    ++i;
  }
  net_.Step(boot_obs_, &boot_state_, &boot_logits_, &boot_values_, &boot_ws_);
  float* out = rollout_->bootstrap_value(acted_step_);
  for (int e = 0, i = 0; e < envs_; ++e)
    if (truncated_[e]) out[e] = boot_values_[i++];
}

// ---------------------------------------------------------------- acting
float DroneAgent::SampleAction(const float* logits, int* action) {
  return SampleCategorical(logits, rng_, action);
}

const bus::ActionMsg& DroneAgent::Act() {
  if (phase_ >= 0 || rollout_ready_ || tick_ < 0 || tick_ == acted_tick_) return action_;
  const bool train = mode_ == AgentMode::kTrain;
  int s = -1;
  if (train) {
    // Rollouts cover ticks [kT, (k+1)T), aligned across the agents of a world.
    if (!collecting_ && tick_ % steps_ == 0) collecting_ = true;
    if (collecting_) s = int(tick_ % steps_);
    if (s == 0) rollout_episodes_ = 0, rollout_reward_sum_ = rollout_reward_n_ = 0;
  }
  state_.ResetRows(start_);
  if (s >= 0) rollout_->StoreInputs(s, state_, obs_, start_, valid_);
  net_.StepRows(obs_.data(), envs_, &state_, &logits_, &values_);
  for (int e = 0; e < envs_; ++e) {
    // logits_ is column-major envs x 8: gather the row.
    float l[kNumActions];
    for (int k = 0; k < kNumActions; ++k) l[k] = logits_(e, k);
    int a = 0;
    if (train) {
      const float logp = valid_[e] ? SampleAction(l, &a) : 0.f;
      if (s >= 0) rollout_->StoreAction(s, e, a, logp, values_[e]);
    } else if (valid_[e]) {
      a = int(std::max_element(l, l + kNumActions) - l);  // first maximum, as Eigen's maxCoeff
    }
    action_.actions[size_t(e)] = uint8_t(a);
  }
  action_.tick = tick_;
  acted_tick_ = tick_;
  acted_step_ = s;
  return action_;
}

// ---------------------------------------------------------------- update
void DroneAgent::ComputeGradient(int k, bus::GradientMsg* out) {
  const auto& L = config_.learner();
  const int mb = L.minibatches(), n_seq = rollout_->sequences(), m = k % mb;
  // PpoTrainer::Update: one shuffle per epoch, then its minibatches in order.
  if (m == 0) rollout_->Shuffle(rng_, &order_);
  const int begin = int(int64_t(n_seq) * m / mb), end = int(int64_t(n_seq) * (m + 1) / mb);
  rollout_->Gather(order_, begin, end, &batch_);
  out->grad.resize(size_t(net_.num_params()));
  const nn::LossStats s =
      nn::ComputePpoGradient(net_, batch_, nn::PpoHyperFromProto(L), &ws_, out->grad.data());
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
}

}  // namespace uavloc
