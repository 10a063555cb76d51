#include "agent/learned/rollout.h"

#include <gtest/gtest.h>

#include "agent/learned/reward_scaler.h"

namespace uavloc {
namespace {

nn::NetConfig SmallNet() {
  nn::NetConfig c;
  c.obs_dim = 3;
  c.lstm_hidden = 4;
  c.head_hidden = 4;
  return c;
}

// GIVEN one row of 4 steps, WHEN GAE runs, THEN it matches the recursion by hand.
TEST(Rollout, GaeMatchesHandComputation) {
  Rollout r(4, 1, 2, 3, SmallNet());
  const float rew[4] = {1, 2, 3, 4}, val[4] = {0.5f, 0.25f, 1.f, 2.f};
  for (int t = 0; t < 4; ++t) {
    *r.reward(t) = rew[t];
    *r.value(t) = val[t];
    *r.valid(t) = 1;
  }
  const float g = 0.9f, l = 0.8f, last = 3.f;
  r.ComputeAdvantages(&last, g, l);
  double adv = 0, next = last;
  double expect[4];
  for (int t = 3; t >= 0; --t) {
    const double delta = rew[t] + g * next - val[t];
    adv = delta + g * l * adv;
    expect[t] = adv;
    next = val[t];
  }
  for (int t = 0; t < 4; ++t) {
    EXPECT_NEAR(r.advantages()[t], expect[t], 1e-5) << "t=" << t;
    EXPECT_NEAR(r.returns()[t], expect[t] + val[t], 1e-5) << "t=" << t;
  }
}

// A terminal step neither bootstraps nor carries advantage across; a
// truncated one bootstraps from V(final observation); padding is zero.
TEST(Rollout, TerminalTruncatedAndPaddingCutTheChain) {
  Rollout r(4, 1, 2, 3, SmallNet());
  for (int t = 0; t < 4; ++t) {
    *r.reward(t) = 1.f;
    *r.value(t) = 0.5f;
    *r.valid(t) = 1;
  }
  *r.terminal(0) = 1;          // crash at t=0
  *r.truncated(1) = 1;         // time limit at t=1
  *r.bootstrap_value(1) = 10.f;
  *r.valid(2) = 0;             // padding
  const float g = 0.9f, l = 0.8f, last = 7.f;
  r.ComputeAdvantages(&last, g, l);
  EXPECT_NEAR(r.advantages()[0], 1.f - 0.5f, 1e-6);
  EXPECT_NEAR(r.advantages()[1], 1.f + g * 10.f - 0.5f, 1e-5);
  EXPECT_EQ(r.advantages()[2], 0.f);
  EXPECT_NEAR(r.advantages()[3], 1.f + g * last - 0.5f, 1e-5);
}

// Sequences of L steps are gathered time-major with their stored state.
TEST(Rollout, GatherIsTimeMajorWithStoredState) {
  const nn::NetConfig net = SmallNet();
  Rollout r(4, 2, 2, 3, net);  // 2 chunks x 2 rows = 4 sequences
  nn::RecurrentState st;
  st.Resize(net, 2);
  for (int t = 0; t < 4; ++t) {
    for (int row = 0; row < 2; ++row) {
      r.obs(t)[row * 3] = float(10 * t + row);
      r.action(t)[row] = t;
      r.valid(t)[row] = 1;
    }
    st.h.setConstant(float(t));
    r.StoreState(t, st);
  }
  std::vector<int32_t> order = {3, 0};  // seq 3 = chunk 1, row 1; seq 0 = chunk 0, row 0
  nn::SequenceBatch b;
  r.Gather(order, 0, 2, &b);
  ASSERT_EQ(b.n_seq, 2);
  EXPECT_EQ(b.obs(0, 0), 21.f);  // t=2 row 1
  EXPECT_EQ(b.obs(1, 0), 0.f);   // t=0 row 0
  EXPECT_EQ(b.obs(2, 0), 31.f);  // t=3 row 1
  EXPECT_EQ(b.obs(3, 0), 10.f);  // t=1 row 0
  EXPECT_EQ(b.actions[2], 3);
  EXPECT_EQ(b.h0(0, 0), 2.f);  // state stored at t=2
  EXPECT_EQ(b.h0(1, 0), 0.f);
}

TEST(Rollout, ShuffleIsAPermutationAndSeeded) {
  Rollout r(8, 3, 4, 3, SmallNet());
  std::mt19937_64 a(5), b(5);
  std::vector<int32_t> x, y;
  r.Shuffle(a, &x);
  r.Shuffle(b, &y);
  EXPECT_EQ(x, y);
  std::vector<int32_t> sorted = x;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < int(sorted.size()); ++i) EXPECT_EQ(sorted[i], i);
}

TEST(RewardScaler, DividesByStdOfDiscountedReturns) {
  RewardScaler s(2, 0.5f);
  const float r[2] = {2.f, 4.f};
  const uint8_t v[2] = {1, 1};
  s.Observe(r, v);  // returns 2 and 4: mean 3, var 1 (merged with the prior)
  const double var = s.stats().var;
  EXPECT_GT(var, 0.9);
  EXPECT_LT(var, 1.1);
  EXPECT_NEAR(s.Scale(3.f), 3.f / std::sqrt(var + 1e-8), 1e-5);
}

}  // namespace
}  // namespace uavloc
