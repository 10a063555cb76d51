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

// A correctly rounded square root in Eigen's packets as in its scalars. Eigen
// 3.4 with EIGEN_FAST_MATH (its default) takes .sqrt() of a float packet as
// rsqrt + one Newton step on SSE, AVX and AVX-512 (an ulp off for ~40 % of
// inputs), but std::sqrt for the elements it does one by one: those before
// the destination's first aligned element and after its last full packet.
// A parameter's step then depended on where its buffer starts, and a solo
// agent's local step on a std::vector copy differed from the trainer's on the
// Network's aligned parameters (docs/security.md, "It was the packet square
// root"). With this, every element gets the same IEEE sqrt.
struct ExactSqrt {
  float operator()(float x) const { return std::sqrt(x); }
  template <typename Packet>
  Packet packetOp(const Packet& x) const {
    // Where no instruction is named below: lane by lane (still exact).
    using Eigen::internal::unpacket_traits;
    alignas(64) float lane[unpacket_traits<Packet>::size];
    Eigen::internal::pstoreu(lane, x);
    for (float& f : lane) f = std::sqrt(f);
    return Eigen::internal::ploadu<Packet>(lane);
  }
#ifdef EIGEN_VECTORIZE_SSE
  Eigen::internal::Packet4f packetOp(const Eigen::internal::Packet4f& x) const {
    return _mm_sqrt_ps(x);
  }
#endif
#ifdef EIGEN_VECTORIZE_AVX
  Eigen::internal::Packet8f packetOp(const Eigen::internal::Packet8f& x) const {
    return _mm256_sqrt_ps(x);
  }
#endif
#ifdef EIGEN_VECTORIZE_AVX512
  Eigen::internal::Packet16f packetOp(const Eigen::internal::Packet16f& x) const {
    return _mm512_sqrt_ps(x);
  }
#endif
};

}  // namespace
}  // namespace uavloc::nn

template <>
struct Eigen::internal::functor_traits<uavloc::nn::ExactSqrt> {
  enum { Cost = 5 * NumTraits<float>::MulCost, PacketAccess = packet_traits<float>::HasSqrt };
};

namespace uavloc::nn {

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
  p -= step_size * m / (v.unaryExpr(ExactSqrt()) / sqrt_bc2 + options_.eps);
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
