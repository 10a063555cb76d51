// Adam against the torch.optim.Adam update rule, gradient-norm clipping, and the
// checkpoint round trip of parameters and optimiser state.
#include "common/nn/adam.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "common/nn/serialize.h"

namespace uavloc::nn {
namespace {

// torch.optim.Adam (foreach=False, amsgrad=False, weight_decay=0) in double.
struct ReferenceAdam {
  double b1, b2, eps;
  std::vector<double> m, v;
  int step = 0;
  void Step(std::vector<double>* p, const std::vector<double>& g, double lr) {
    ++step;
    for (size_t i = 0; i < p->size(); ++i) {
      m[i] = b1 * m[i] + (1 - b1) * g[i];
      v[i] = b2 * v[i] + (1 - b2) * g[i] * g[i];
      const double denom = std::sqrt(v[i]) / std::sqrt(1 - std::pow(b2, step)) + eps;
      (*p)[i] -= lr / (1 - std::pow(b1, step)) * m[i] / denom;
    }
  }
};

TEST(Adam, FirstStepMovesEachParameterByLearningRateTimesSign) {
  // GIVEN zero moments WHEN one step is taken
  Adam adam(3, {.beta1 = 0.9f, .beta2 = 0.999f, .eps = 1e-8f});
  std::vector<float> p = {1.0f, -2.0f, 0.5f};
  const std::vector<float> g = {0.3f, -4.0f, 1e-3f};
  adam.Step(p.data(), g.data(), 0.01f);
  // THEN the bias-corrected update is lr * g / (|g| + eps), i.e. about lr * sign(g)
  EXPECT_NEAR(p[0], 1.0f - 0.01f, 1e-6);
  EXPECT_NEAR(p[1], -2.0f + 0.01f, 1e-6);
  EXPECT_NEAR(p[2], 0.5f - 0.01f * 1e-3f / (1e-3f + 1e-8f), 1e-6);
  EXPECT_EQ(adam.step(), 1);
}

TEST(Adam, MatchesTorchUpdateRuleOverManySteps) {
  // GIVEN random gradients and a decaying learning rate (the caller's schedule)
  const int n = 257;
  Adam adam(n, {.beta1 = 0.9f, .beta2 = 0.999f, .eps = 1e-5f});
  ReferenceAdam ref{0.9, 0.999, 1e-5, std::vector<double>(n), std::vector<double>(n)};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  std::vector<float> p(n), g(n);
  std::vector<double> pd(n), gd(n);
  for (int i = 0; i < n; ++i) pd[i] = p[i] = static_cast<float>(normal(rng));
  // WHEN 50 steps are taken by both
  for (int s = 0; s < 50; ++s) {
    for (int i = 0; i < n; ++i) gd[i] = g[i] = static_cast<float>(normal(rng) * (1 + i % 3));
    const float lr = 3e-4f * (1.0f - s / 50.0f);
    adam.Step(p.data(), g.data(), lr);
    ref.Step(&pd, gd, lr);
  }
  // THEN parameters and moments agree to float precision (the moments
  // accumulate float rounding of 1 - beta, hence a relative bound)
  for (int i = 0; i < n; ++i) {
    ASSERT_NEAR(p[i], pd[i], 1e-6) << i;
    ASSERT_NEAR(adam.m()[i], ref.m[i], 1e-4 * std::abs(ref.m[i]) + 1e-7) << i;
    ASSERT_NEAR(adam.v()[i], ref.v[i], 1e-4 * std::abs(ref.v[i]) + 1e-7) << i;
  }
}

TEST(Adam, RejectsInvalidOptionsAndState) {
  EXPECT_THROW(Adam(4, {.beta1 = 1.0f}), std::invalid_argument);
  EXPECT_THROW(Adam(4, {.eps = 0.0f}), std::invalid_argument);
  Adam adam(4);
  EXPECT_THROW(adam.SetState(1, std::vector<float>(3), std::vector<float>(4)),
               std::invalid_argument);
  EXPECT_THROW(adam.SetState(-1, std::vector<float>(4), std::vector<float>(4)),
               std::invalid_argument);
}

TEST(ClipGradNorm, ScalesOnlyWhenAboveTheLimit) {
  struct Case {
    std::vector<float> g;
    float max_norm;
    double norm;
    std::vector<float> expected;
  };
  const Case cases[] = {
      {{3.0f, 4.0f}, 0.5f, 5.0, {0.3f, 0.4f}},  // clipped to norm 0.5
      {{0.3f, 0.4f}, 1.0f, 0.5, {0.3f, 0.4f}},  // under the limit: untouched
      {{3.0f, 4.0f}, 0.0f, 5.0, {3.0f, 4.0f}},  // disabled
  };
  for (const Case& c : cases) {
    std::vector<float> g = c.g;
    // WHEN clipped THEN the pre-clip norm is returned and g scaled (torch's 1e-6 guard)
    EXPECT_NEAR(ClipGradNorm(g.data(), static_cast<int64_t>(g.size()), c.max_norm), c.norm, 1e-6);
    for (size_t i = 0; i < g.size(); ++i) EXPECT_NEAR(g[i], c.expected[i], 1e-6) << c.max_norm;
  }
}

TEST(NnCheckpoint, ParamsAndAdamStateRoundTripThroughProto) {
  // GIVEN an initialised network and an optimiser that has taken steps
  const NetConfig config{
      .obs_dim = 17, .lstm_hidden = 16, .head_hidden = 8, .separate_critic_lstm = true};
  Network net(config);
  std::mt19937_64 rng(3);
  net.Init(&rng);
  Adam adam(net.num_params());
  std::vector<float> grad(net.num_params(), 0.1f);
  adam.Step(net.params(), grad.data(), 1e-3f);
  adam.Step(net.params(), grad.data(), 1e-3f);
  // WHEN both are written to protos and read into fresh objects
  proto::PolicyPb policy;
  proto::AdamStatePb state;
  ParamsToProto(net, &policy);
  AdamToProto(adam, &state);
  Network loaded(config);
  Adam restored(net.num_params());
  ParamsFromProto(policy, &loaded);
  AdamFromProto(state, &restored);
  // THEN everything is bit-identical, with one named tensor per parameter block
  EXPECT_EQ(policy.param_size(), static_cast<int>(net.Parameters().size()));
  EXPECT_EQ(policy.param(0).name(), "lstm.weight_ih");
  EXPECT_TRUE(loaded.param_vector() == net.param_vector());
  EXPECT_EQ(restored.step(), 2);
  EXPECT_EQ(restored.m(), adam.m());
  EXPECT_EQ(restored.v(), adam.v());
}

TEST(NnCheckpoint, RejectsTensorsOfAnotherArchitecture) {
  // GIVEN weights of a 16-unit LSTM
  Network small({.obs_dim = 17, .lstm_hidden = 16});
  proto::PolicyPb policy;
  ParamsToProto(small, &policy);
  // WHEN loaded into a 32-unit network THEN the error names the tensor, and
  // the target keeps its parameters
  Network big({.obs_dim = 17, .lstm_hidden = 32});
  big.param_vector().setConstant(0.5f);
  try {
    ParamsFromProto(policy, &big);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lstm.weight_ih"), std::string::npos) << e.what();
  }
  EXPECT_EQ(big.param_vector().minCoeff(), 0.5f);
}

}  // namespace
}  // namespace uavloc::nn
