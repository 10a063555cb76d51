// The optimiser step does not depend on where its buffers start. A solo DDS
// agent takes the trainer's step itself (topology.solo_local_step) on
// std::vector copies — malloc's 16-byte alignment, 16 bytes past a 64-byte
// line when mmapped — while the trainer steps its Network's 64-byte aligned
// parameters; the two must agree bit for bit. Eigen vectorises from the first
// aligned element and computes the elements before it and after the last
// full packet one by one, so any difference between its packet and scalar
// arithmetic (Eigen 3.4's fast packet sqrt, FMA contraction) would make an
// element's step depend on the buffer's address (docs/security.md, "It was
// the packet square root").
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/gradient_step.h"

namespace uavloc::nn {
namespace {

// 4099 = 256 packets of 16 floats + 3: every packet width leaves a tail.
constexpr int kN = 4099;

// Parameters near zero (as the biases start) show every bit of their step.
void Draw(std::mt19937_64* rng, std::vector<float>* p, std::vector<std::vector<float>>* grads) {
  std::normal_distribution<float> normal;
  p->resize(kN);
  for (int i = 0; i < kN; ++i) (*p)[i] = i % 4 != 3 ? 0.f : 0.05f * normal(*rng);
  for (auto& g : *grads) {
    g.resize(kN);
    for (int i = 0; i < kN; ++i) g[i] = 0.02f * normal(*rng) * float(1 + i % 5);
  }
}

bool SameBits(const float* a, const float* b, int n, int* first) {
  for (int i = 0; i < n; ++i)
    if (std::memcmp(a + i, b + i, sizeof(float)) != 0) return *first = i, false;
  return true;
}

TEST(LocalStep, GradientStepIsTheSameWhereverTheBuffersStart) {
  // GIVEN the trainer's layout (64-byte aligned parameters) and three rounds'
  // gradients whose norm is clipped (learner.max_grad_norm 0.5)
  proto::LearnerConfig learner;
  learner.set_max_grad_norm(0.5f);
  std::mt19937_64 rng(11);
  std::vector<float> p0;
  std::vector<std::vector<float>> grads(3);
  Draw(&rng, &p0, &grads);
  Eigen::VectorXf trainer = Eigen::Map<const Eigen::VectorXf>(p0.data(), kN);
  GradientStep trainer_step(learner, kN);
  std::vector<std::vector<float>> after;  // the trainer's parameters after each step
  for (auto g : grads) {
    trainer_step.Apply(trainer.data(), g.data(), 0);
    after.emplace_back(trainer.data(), trainer.data() + kN);
  }
  // WHEN the same steps are taken on copies starting 1..15 floats past a
  // 64-byte line (the agent's std::vector is one of them), the gradient too
  for (int offset = 1; offset < 16; ++offset) {
    Eigen::VectorXf pbuf(kN + 16), gbuf(kN + 16);  // 64-byte aligned storage
    float* p = pbuf.data() + offset;
    float* g = gbuf.data() + (offset * 7) % 16;
    std::memcpy(p, p0.data(), sizeof(float) * kN);
    GradientStep agent_step(learner, kN);
    for (size_t s = 0; s < grads.size(); ++s) {
      std::memcpy(g, grads[s].data(), sizeof(float) * kN);
      agent_step.Apply(p, g, 0);
      // THEN every step's parameters and moments are the trainer's, bit for bit
      int i = -1;
      ASSERT_TRUE(SameBits(p, after[s].data(), kN, &i))
          << "offset " << offset << ", step " << s + 1 << ": parameter " << i << " is "
          << p[i] << ", the aligned step's " << after[s][i];
    }
    int i = -1;
    EXPECT_TRUE(SameBits(agent_step.adam().v().data(), trainer_step.adam().v().data(), kN, &i))
        << "offset " << offset << ": v[" << i << "]";
    EXPECT_TRUE(SameBits(agent_step.adam().m().data(), trainer_step.adam().m().data(), kN, &i))
        << "offset " << offset << ": m[" << i << "]";
  }
}

TEST(LocalStep, AdamIsTheScalarFormulaOnEveryKernelLevel) {
#ifdef __FP_FAST_FMAF
  GTEST_SKIP() << "this test's own arithmetic may be fused here (an FMA target)";
#endif
  // GIVEN torch's update in float, op by op, with a correctly rounded sqrt
  // (this file is built for baseline x86-64: no fused multiply-add)
  std::mt19937_64 rng(5);
  std::vector<float> p, ref;
  std::vector<std::vector<float>> grads(4);
  Draw(&rng, &p, &grads);
  ref = p;
  std::vector<float> m(kN, 0.f), v(kN, 0.f);
  const float b1 = 0.9f, b2 = 0.999f, eps = 1e-5f, lr = 3e-4f;
  Adam adam(kN, {b1, b2, eps});
  for (size_t s = 0; s < grads.size(); ++s) {
    const double bc1 = 1.0 - std::pow(double(b1), double(s + 1));
    const double bc2 = 1.0 - std::pow(double(b2), double(s + 1));
    const float step_size = float(lr / bc1), sqrt_bc2 = float(std::sqrt(bc2));
    const std::vector<float>& g = grads[s];
    for (int i = 0; i < kN; ++i) {
      m[i] = b1 * m[i] + (1.0f - b1) * g[i];
      v[i] = b2 * v[i] + (1.0f - b2) * (g[i] * g[i]);
      ref[i] -= step_size * m[i] / (std::sqrt(v[i]) / sqrt_bc2 + eps);
    }
    // WHEN the kernel library the loader picked takes the same step
    adam.Step(p.data(), g.data(), lr);
    // THEN it is that formula bit for bit: the level's packets change nothing
    int i = -1;
    ASSERT_TRUE(SameBits(p.data(), ref.data(), kN, &i))
        << "step " << s + 1 << ": parameter " << i << " is " << p[i] << ", the formula's " << ref[i];
  }
}

}  // namespace
}  // namespace uavloc::nn
