#include "common/nn/gradient_step.h"

#include <algorithm>

namespace uavloc::nn {

GradientStep::GradientStep(const proto::LearnerConfig& learner, int64_t num_params)
    : learner_(learner), adam_(num_params, AdamOptions{0.9f, 0.999f, learner.adam_eps()}) {}

float GradientStep::LearningRate(int64_t env_steps) const {
  const float lr = learner_.learning_rate();
  if (!learner_.lr_linear_decay() || learner_.total_env_steps() <= 0) return lr;
  const double left = 1.0 - double(env_steps) / double(learner_.total_env_steps());
  return float(lr * std::max(0.0, left));
}

double GradientStep::Apply(float* params, float* grad, int64_t env_steps) {
  const double norm = ClipGradNorm(grad, adam_.size(), learner_.max_grad_norm());
  adam_.Step(params, grad, LearningRate(env_steps));
  return norm;
}

}  // namespace uavloc::nn
