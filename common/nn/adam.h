// Adam (Kingma & Ba 2015) exactly as torch.optim.Adam computes it (bias
// corrections applied to the step size and to sqrt(v), eps added after the
// correction), plus torch's global gradient-norm clipping
// (clip_grad_norm_). The learning rate is taken per step, so schedules such
// as linear decay are the caller's job. The state (m, v, step) is exposed for
// checkpoints. Not thread-safe; one optimiser per parameter vector.
#pragma once

#include <cstdint>
#include <vector>

namespace uavloc::nn {

struct AdamOptions {
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-5f;  // learner.adam_eps (sb3 uses 1e-5, torch's default 1e-8)
};

class Adam {
 public:
  // n: number of parameters. Throws std::invalid_argument on betas outside
  // [0, 1) or eps <= 0.
  Adam(int64_t n, const AdamOptions& options = {});

  // One update of params[0..n) from grad[0..n) with learning rate lr.
  void Step(float* params, const float* grad, float lr);

  int64_t size() const { return static_cast<int64_t>(m_.size()); }
  int64_t step() const { return step_; }
  const std::vector<float>& m() const { return m_; }
  const std::vector<float>& v() const { return v_; }
  const AdamOptions& options() const { return options_; }
  // Restores a checkpointed state. Throws std::invalid_argument when m or v do
  // not hold size() values or step < 0.
  void SetState(int64_t step, const std::vector<float>& m, const std::vector<float>& v);
  void Reset();  // step 0, moments 0

 private:
  AdamOptions options_;
  int64_t step_ = 0;
  std::vector<float> m_, v_;
};

// sqrt(sum grad^2), accumulated in double.
double GradNorm(const float* grad, int64_t n);
// torch.nn.utils.clip_grad_norm_: scales grad by max_norm / (norm + 1e-6) when
// that is < 1. Returns the norm before clipping. max_norm <= 0 disables.
double ClipGradNorm(float* grad, int64_t n, float max_norm);

}  // namespace uavloc::nn
