// One optimiser step of PPO as every learner takes it: torch's global
// gradient-norm clipping (learner.max_grad_norm), then Adam with the scheduled
// learning rate (learner.learning_rate, learner.lr_linear_decay over
// learner.total_env_steps). It lives here, below the agent and the trainer,
// because both take it: the trainer for every round, and a solo DDS agent for
// its local step (topology.solo_local_step), which must match the trainer's
// bit for bit. Not thread-safe; one per parameter vector.
#pragma once

#include <cstdint>

#include "common/nn/adam.h"
#include "common/proto/config.pb.h"

namespace uavloc::nn {

class GradientStep {
 public:
  GradientStep(const proto::LearnerConfig& learner, int64_t num_params);

  // Clips `grad` (num_params floats) in place, then one Adam step of `params`
  // at the learning rate for `env_steps`. Returns the norm before clipping.
  double Apply(float* params, float* grad, int64_t env_steps);
  float LearningRate(int64_t env_steps) const;

  Adam& adam() { return adam_; }
  const Adam& adam() const { return adam_; }

 private:
  proto::LearnerConfig learner_;
  Adam adam_;
};

}  // namespace uavloc::nn
