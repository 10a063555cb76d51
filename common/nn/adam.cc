#include "common/nn/adam.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace uavloc::nn {
namespace {

using ArrayMap = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXf>;

}  // namespace

Adam::Adam(int64_t n, const AdamOptions& options)
    : options_(options), m_(static_cast<size_t>(n), 0.0f), v_(static_cast<size_t>(n), 0.0f) {
  auto beta_ok = [](float b) { return b >= 0.0f && b < 1.0f; };
  if (!beta_ok(options.beta1) || !beta_ok(options.beta2)) {
    throw std::invalid_argument("Adam: beta1 = " + std::to_string(options.beta1) + ", beta2 = " +
                                std::to_string(options.beta2) + ": both must be in [0, 1)");
  }
  if (!(options.eps > 0.0f)) {
    throw std::invalid_argument("Adam: eps = " + std::to_string(options.eps) + ": must be > 0");
  }
}

void Adam::Step(float* params, const float* grad, float lr) {
  ++step_;
  const Eigen::Index n = static_cast<Eigen::Index>(m_.size());
  ArrayMap m(m_.data(), n), v(v_.data(), n), p(params, n);
  const ConstArrayMap g(grad, n);
  const float b1 = options_.beta1, b2 = options_.beta2;
  m = b1 * m + (1.0f - b1) * g;
  v = b2 * v + (1.0f - b2) * g.square();
  // torch computes the corrections in double (Python floats).
  const double bc1 = 1.0 - std::pow(double(b1), double(step_));
  const double bc2 = 1.0 - std::pow(double(b2), double(step_));
  const float step_size = static_cast<float>(lr / bc1);
  const float sqrt_bc2 = static_cast<float>(std::sqrt(bc2));
  p -= step_size * m / (v.sqrt() / sqrt_bc2 + options_.eps);
}

void Adam::SetState(int64_t step, const std::vector<float>& m, const std::vector<float>& v) {
  if (step < 0 || m.size() != m_.size() || v.size() != v_.size()) {
    throw std::invalid_argument("Adam::SetState: step " + std::to_string(step) + ", |m| " +
                                std::to_string(m.size()) + ", |v| " + std::to_string(v.size()) +
                                ": expected step >= 0 and " + std::to_string(m_.size()) +
                                " moments each");
  }
  step_ = step;
  m_ = m;
  v_ = v;
}

void Adam::Reset() {
  step_ = 0;
  std::fill(m_.begin(), m_.end(), 0.0f);
  std::fill(v_.begin(), v_.end(), 0.0f);
}

double GradNorm(const float* grad, int64_t n) {
  return std::sqrt(ConstArrayMap(grad, n).cast<double>().square().sum());
}

double ClipGradNorm(float* grad, int64_t n, float max_norm) {
  const double norm = GradNorm(grad, n);
  if (max_norm <= 0.0f) return norm;
  const double coef = max_norm / (norm + 1e-6);
  if (coef < 1.0) ArrayMap(grad, n) *= static_cast<float>(coef);
  return norm;
}

}  // namespace uavloc::nn
