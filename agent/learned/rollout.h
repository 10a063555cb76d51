// Rollout storage for recurrent PPO (Pleines et al. 2022, "Generalization,
// Mayhems and Limits in Recurrent Proximal Policy Optimization"): T steps x R
// rows (one row per env and drone), the recurrent state at the start of every
// sequence of L steps, GAE with time-limit bootstrapping, and the gathering of
// shuffled sequences into minibatches. All buffers are allocated once.
//
// Row semantics at step t: `valid` = the drone was flying when it decided (a
// crashed drone's later steps are padding, masked from every loss and from the
// advantage statistics); `terminal` = the step ended the drone's episode for
// real (crash, success, no drone left) so nothing is bootstrapped; `truncated`
// = the time limit ended it, so the return is bootstrapped from
// `bootstrap_value` = V(final observation), not treated as terminal.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "common/nn/network.h"
#include "common/nn/ppo_loss.h"

namespace uavloc {

class Rollout {
 public:
  Rollout(int steps, int rows, int seq_len, int obs_dim, const nn::NetConfig& net);

  int steps() const { return steps_; }
  int rows() const { return rows_; }
  int seq_len() const { return seq_len_; }
  int sequences() const { return rows_ * (steps_ / seq_len_); }
  int64_t valid_samples() const;

  // Per step t: pointers into row-major storage (row t * rows + r).
  float* obs(int t) { return obs_.data() + size_t(t) * rows_ * obs_dim_; }
  int32_t* action(int t) { return action_.data() + size_t(t) * rows_; }
  float* logp(int t) { return logp_.data() + size_t(t) * rows_; }
  float* value(int t) { return value_.data() + size_t(t) * rows_; }
  float* reward(int t) { return reward_.data() + size_t(t) * rows_; }
  uint8_t* valid(int t) { return valid_.data() + size_t(t) * rows_; }
  uint8_t* episode_start(int t) { return start_.data() + size_t(t) * rows_; }
  uint8_t* terminal(int t) { return terminal_.data() + size_t(t) * rows_; }
  uint8_t* truncated(int t) { return truncated_.data() + size_t(t) * rows_; }
  float* bootstrap_value(int t) { return bootstrap_.data() + size_t(t) * rows_; }
  // Recurrent state entering step t, stored when t is a sequence start.
  void StoreState(int t, const nn::RecurrentState& state);
  // What the policy sees at step t, for every row: the entering state (at
  // sequence starts), observations (rows x obs_dim), episode starts, validity.
  void StoreInputs(int t, const nn::RecurrentState& state, std::span<const float> obs,
                   std::span<const uint8_t> episode_start, std::span<const uint8_t> valid);
  // What the policy did at step t in row r.
  void StoreAction(int t, int r, int32_t action, float logp, float value) {
    const size_t i = size_t(t) * rows_ + r;
    action_[i] = action, logp_[i] = logp, value_[i] = value;
  }
  // The imitation teacher's move for the observation of step t in row r, -1
  // = none (learner.imitation_teacher: a label, never an input).
  void StoreTeacher(int t, int r, int32_t move) { teacher_[size_t(t) * rows_ + r] = move; }
  int32_t teacher(int t, int r) const { return teacher_[size_t(t) * rows_ + r]; }
  // Its distribution over the moves (learner.imitation_temperature; 8
  // floats): copied into the batches' teacher_target. Rows never stored keep
  // zeros, the one-hot of their move.
  void StoreTeacherTarget(int t, int r, std::span<const float> p);

  // GAE(gamma, lambda); `last_value[r]` = V of the observation after the rollout.
  void ComputeAdvantages(const float* last_value, float gamma, float lambda);
  const std::vector<float>& advantages() const { return adv_; }
  const std::vector<float>& returns() const { return ret_; }
  // Explained variance of the value predictions over the valid samples (after
  // ComputeAdvantages), for the logs of both runtimes.
  double ExplainedVariance() const;

  // Sequence ids 0..sequences()-1 shuffled by `rng` (sequence = chunk * rows + row).
  void Shuffle(std::mt19937_64& rng, std::vector<int32_t>* order) const;
  // Fills `batch` (time-major, row t * n + i) with the sequences order[begin, end).
  void Gather(const std::vector<int32_t>& order, int begin, int end, nn::SequenceBatch* batch) const;

 private:
  int steps_, rows_, seq_len_, obs_dim_;
  nn::NetConfig net_;
  std::vector<float> obs_, logp_, value_, reward_, bootstrap_, adv_, ret_;
  std::vector<int32_t> action_, teacher_;
  std::vector<float> teacher_target_;  // [step * rows + row][move]; empty until stored
  std::vector<uint8_t> valid_, start_, terminal_, truncated_;
  // [chunk][state component] matrices, rows x hidden.
  std::vector<nn::RecurrentState> chunk_state_;
};

}  // namespace uavloc
