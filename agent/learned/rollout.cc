#include "agent/learned/rollout.h"

#include <algorithm>
#include <numeric>

#include "common/grid.h"

namespace uavloc {

Rollout::Rollout(int steps, int rows, int seq_len, int obs_dim, const nn::NetConfig& net)
    : steps_(steps), rows_(rows), seq_len_(seq_len), obs_dim_(obs_dim), net_(net) {
  const size_t n = size_t(steps) * rows;
  obs_.assign(n * obs_dim, 0.f);
  logp_.assign(n, 0.f);
  value_.assign(n, 0.f);
  reward_.assign(n, 0.f);
  bootstrap_.assign(n, 0.f);
  adv_.assign(n, 0.f);
  ret_.assign(n, 0.f);
  action_.assign(n, 0);
  teacher_.assign(n, -1);
  valid_.assign(n, 0);
  start_.assign(n, 0);
  terminal_.assign(n, 0);
  truncated_.assign(n, 0);
  chunk_state_.resize(steps / seq_len);
  for (auto& s : chunk_state_) s.Resize(net, rows);
}

void Rollout::StoreTeacherTarget(int t, int r, std::span<const float> p) {
  if (teacher_target_.empty()) teacher_target_.assign(size_t(steps_) * rows_ * kNumActions, 0.f);
  const size_t i = (size_t(t) * rows_ + r) * kNumActions;
  for (int m = 0; m < kNumActions && size_t(m) < p.size(); ++m)
    teacher_target_[i + size_t(m)] = p[size_t(m)];
}

int64_t Rollout::valid_samples() const {
  return std::count_if(valid_.begin(), valid_.end(), [](uint8_t v) { return v != 0; });
}

void Rollout::StoreState(int t, const nn::RecurrentState& state) {
  if (t % seq_len_ != 0) return;
  nn::RecurrentState& dst = chunk_state_[t / seq_len_];
  dst.h = state.h;  // same shapes: no allocation
  dst.c = state.c;
  dst.critic_h = state.critic_h;
  dst.critic_c = state.critic_c;
}

void Rollout::StoreInputs(int t, const nn::RecurrentState& state, std::span<const float> obs_in,
                          std::span<const uint8_t> start_in, std::span<const uint8_t> valid_in) {
  StoreState(t, state);
  std::copy(obs_in.begin(), obs_in.end(), obs(t));
  std::copy(start_in.begin(), start_in.end(), episode_start(t));
  std::copy(valid_in.begin(), valid_in.end(), valid(t));
}

void Rollout::ComputeAdvantages(const float* last_value, float gamma, float lambda) {
  // Backwards per row. A valid step's successor is step t+1 of the same row
  // unless the step ended the drone's episode: terminal -> no bootstrap,
  // truncated -> bootstrap from V(final observation), and in both cases the
  // GAE chain restarts (the next step belongs to another episode).
  for (int r = 0; r < rows_; ++r) {
    float gae = 0.f;
    float next_value = last_value[r];
    for (int t = steps_ - 1; t >= 0; --t) {
      const size_t i = size_t(t) * rows_ + r;
      if (!valid_[i]) {
        adv_[i] = ret_[i] = 0.f;
        gae = 0.f;
        next_value = 0.f;
        continue;
      }
      float bootstrap = next_value, carry = gae;
      if (terminal_[i]) {
        bootstrap = 0.f;
        carry = 0.f;
      } else if (truncated_[i]) {
        bootstrap = bootstrap_[i];
        carry = 0.f;
      }
      const float delta = reward_[i] + gamma * bootstrap - value_[i];
      gae = delta + gamma * lambda * carry;
      adv_[i] = gae;
      ret_[i] = gae + value_[i];
      next_value = value_[i];
    }
  }
}

void Rollout::Shuffle(std::mt19937_64& rng, std::vector<int32_t>* order) const {
  order->resize(sequences());
  std::iota(order->begin(), order->end(), 0);
  // Fisher–Yates with our own draws: std::shuffle's use of the engine is not
  // specified, and results must not depend on the standard library.
  for (int i = int(order->size()) - 1; i > 0; --i) {
    const int j = int(rng() % uint64_t(i + 1));
    std::swap((*order)[i], (*order)[j]);
  }
}

void Rollout::Gather(const std::vector<int32_t>& order, int begin, int end,
                     nn::SequenceBatch* batch) const {
  const int n = end - begin;
  batch->Resize(net_, n, seq_len_);
  if (!teacher_target_.empty()) batch->teacher_target.setZero(batch->rows(), kNumActions);
  for (int i = 0; i < n; ++i) {
    const int seq = order[begin + i];
    const int chunk = seq / rows_, row = seq % rows_;
    const nn::RecurrentState& st = chunk_state_[chunk];
    if (net_.recurrent) {
      batch->h0.row(i) = st.h.row(row);
      batch->c0.row(i) = st.c.row(row);
      if (net_.separate_critic_lstm) {
        batch->critic_h0.row(i) = st.critic_h.row(row);
        batch->critic_c0.row(i) = st.critic_c.row(row);
      }
    }
    for (int k = 0; k < seq_len_; ++k) {
      const size_t src = size_t(chunk * seq_len_ + k) * rows_ + row;
      const int dst = k * n + i;
      batch->obs.row(dst) =
          Eigen::Map<const Eigen::RowVectorXf>(obs_.data() + src * obs_dim_, obs_dim_);
      batch->mask[dst] = valid_[src] ? 1.f : 0.f;
      batch->episode_start[dst] = start_[src] ? 1.f : 0.f;
      batch->actions[dst] = action_[src];
      batch->teacher[dst] = teacher_[src];
      if (!teacher_target_.empty())  // sized below, before the first sequence
        for (int m = 0; m < kNumActions; ++m)
          batch->teacher_target(dst, m) = teacher_target_[src * kNumActions + size_t(m)];
      batch->old_logp[dst] = logp_[src];
      batch->old_values[dst] = value_[src];
      batch->advantages[dst] = adv_[src];
      batch->returns[dst] = ret_[src];
    }
  }
}

double Rollout::ExplainedVariance() const {
  double n = 0, sy = 0, syy = 0, sd = 0, sdd = 0;
  for (size_t i = 0; i < valid_.size(); ++i) {
    if (!valid_[i]) continue;
    const double y = ret_[i], d = y - value_[i];
    n += 1, sy += y, syy += y * y, sd += d, sdd += d * d;
  }
  if (n < 2) return 0;
  const double var_y = syy / n - (sy / n) * (sy / n), var_d = sdd / n - (sd / n) * (sd / n);
  return var_y > 1e-12 ? 1.0 - var_d / var_y : 0.0;
}

}  // namespace uavloc
