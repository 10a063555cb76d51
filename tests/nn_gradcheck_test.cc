// Finite-difference checks (central differences, double precision) of every
// layer's backward pass and of the full recurrent-PPO loss gradient.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "common/nn/action_mask.h"
#include "common/nn/categorical.h"
#include "common/nn/lstm.h"
#include "common/nn/mlp.h"
#include "common/nn/ppo_loss.h"

namespace uavloc::nn {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kStep = 1e-6;
constexpr double kTolerance = 1e-5;

MatrixXd Uniform(int rows, int cols, std::mt19937_64* rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) m(i, j) = u(*rng);
  }
  return m;
}

// Central differences of f with respect to every entry of *x.
VectorXd NumericGradient(const std::function<double()>& f, double* x, int n) {
  VectorXd g(n);
  for (int i = 0; i < n; ++i) {
    const double keep = x[i];
    x[i] = keep + kStep;
    const double up = f();
    x[i] = keep - kStep;
    const double down = f();
    x[i] = keep;
    g(i) = (up - down) / (2 * kStep);
  }
  return g;
}

// Largest |a - n| / max(|a|, |n|, 1e-3): relative, with an absolute floor for
// entries whose true value is ~0 (there the difference itself is ~1e-10).
double MaxRelativeError(const VectorXd& analytic, const VectorXd& numeric) {
  double worst = 0;
  for (int i = 0; i < analytic.size(); ++i) {
    const double scale = std::max({std::abs(analytic(i)), std::abs(numeric(i)), 1e-3});
    worst = std::max(worst, std::abs(analytic(i) - numeric(i)) / scale);
  }
  return worst;
}

// Views of a flat vector laid out like the network's blocks (T const or not).
template <typename T>
LstmView<T> LstmOver(T* base, int in, int hidden) {
  const int g = 4 * hidden;
  return {MapOf<T, MatrixXd>(base, in, g), MapOf<T, MatrixXd>(base + in * g, hidden, g),
          MapOf<T, RowVecX<double>>(base + (in + hidden) * g, g)};
}
template <typename T>
HeadView<T> HeadOver(T* base, int in, int hid, int out) {
  auto dense = [&base](int rows, int cols) {
    DenseView<T> d{MapOf<T, MatrixXd>(base, rows, cols),
                   MapOf<T, RowVecX<double>>(base + rows * cols, cols)};
    base += rows * cols + cols;
    return d;
  };
  return {dense(in, hid), dense(hid, hid), dense(hid, out)};  // evaluated left to right
}

TEST(NnGradcheck, LstmSequenceAcrossEpisodeResetsMatchesFiniteDifferences) {
  // GIVEN an LSTM over 3 sequences of 5 steps with a reset inside sequence 1
  // (before step 2) and at the start of sequence 2, non-zero initial states.
  const int in = 3, hidden = 4, n_seq = 3, len = 5, rows = n_seq * len, g = 4 * hidden;
  std::mt19937_64 rng(1);
  VectorXd p = Uniform(in * g + hidden * g + g, 1, &rng, 0.7);
  const MatrixXd x = Uniform(rows, in, &rng), h0 = Uniform(n_seq, hidden, &rng);
  const MatrixXd c0 = Uniform(n_seq, hidden, &rng), r = Uniform(rows, hidden, &rng);
  VectorXd episode_start = VectorXd::Zero(rows);
  episode_start(2 * n_seq + 1) = 1;
  episode_start(2) = 1;
  const double* cp = p.data();
  LstmSequence<double> lstm;
  auto loss = [&]() {
    lstm.Forward(LstmOver(cp, in, hidden), x, n_seq, len, episode_start, h0, c0);
    return (lstm.output().array() * r.array()).sum();
  };
  // WHEN the loss sum(r * h) is differentiated analytically and numerically
  loss();
  MatrixXd dh = r;
  VectorXd analytic(p.size());
  lstm.Backward(LstmOver(cp, in, hidden), x, &dh, LstmOver(analytic.data(), in, hidden));
  const VectorXd numeric = NumericGradient(loss, p.data(), static_cast<int>(p.size()));
  // THEN every weight and bias gradient agrees
  EXPECT_LT(MaxRelativeError(analytic, numeric), kTolerance);
}

TEST(NnGradcheck, LstmResetCutsDependenceOnInitialState) {
  // GIVEN a reset before step 2 of sequence 0
  const int in = 2, hidden = 3, n_seq = 2, len = 4, g = 4 * hidden;
  std::mt19937_64 rng(2);
  const VectorXd p = Uniform(in * g + hidden * g + g, 1, &rng);
  const MatrixXd x = Uniform(n_seq * len, in, &rng);
  VectorXd episode_start = VectorXd::Zero(n_seq * len);
  episode_start(2 * n_seq) = 1;
  const auto w = LstmOver(p.data(), in, hidden);
  LstmSequence<double> a, b;
  // WHEN the initial states differ
  a.Forward(w, x, n_seq, len, episode_start, MatrixXd::Zero(n_seq, hidden),
            MatrixXd::Zero(n_seq, hidden));
  b.Forward(w, x, n_seq, len, episode_start, MatrixXd::Ones(n_seq, hidden),
            MatrixXd::Ones(n_seq, hidden));
  // THEN sequence 0 differs before the reset and is identical from it on
  for (int t = 0; t < len; ++t) {
    const double diff = (a.output().row(t * n_seq) - b.output().row(t * n_seq)).norm();
    if (t < 2) {
      EXPECT_GT(diff, 1e-6) << "t=" << t;
    } else {
      EXPECT_EQ(diff, 0.0) << "t=" << t;
    }
  }
}

TEST(NnGradcheck, MlpHeadMatchesFiniteDifferences) {
  // GIVEN a head 4 -> 5 tanh -> 5 tanh -> 3 on 6 samples
  const int in = 4, hid = 5, out = 3, n = 6;
  std::mt19937_64 rng(3);
  VectorXd p = Uniform(in * hid + hid + hid * hid + hid + hid * out + out, 1, &rng);
  MatrixXd x = Uniform(n, in, &rng);
  const MatrixXd r = Uniform(n, out, &rng);
  const double* cp = p.data();
  MlpHead<double> head;
  auto loss = [&]() {
    head.Forward(HeadOver(cp, in, hid, out), x);
    return (head.output().array() * r.array()).sum();
  };
  // WHEN differentiated with respect to the parameters and the input
  loss();
  VectorXd analytic(p.size());
  MatrixXd dx;
  head.Backward(HeadOver(cp, in, hid, out), x, r, HeadOver(analytic.data(), in, hid, out), &dx,
                false);
  const VectorXd numeric = NumericGradient(loss, p.data(), static_cast<int>(p.size()));
  const VectorXd numeric_x = NumericGradient(loss, x.data(), static_cast<int>(x.size()));
  // THEN both agree
  EXPECT_LT(MaxRelativeError(analytic, numeric), kTolerance);
  EXPECT_LT(MaxRelativeError(dx.reshaped(), numeric_x), kTolerance);
}

TEST(NnGradcheck, CategoricalLogProbAndEntropyMatchFiniteDifferences) {
  // GIVEN 5 rows of 8 logits, chosen actions and per-row loss coefficients
  const int n = 5, k = 8;
  std::mt19937_64 rng(4);
  MatrixXd logits = Uniform(n, k, &rng, 3.0);
  const Eigen::VectorXi actions = (Eigen::VectorXi(n) << 0, 7, 3, 3, 5).finished();
  const VectorXd g_logp = Uniform(n, 1, &rng), g_ent = Uniform(n, 1, &rng);
  MatrixXd logp;
  VectorXd scratch, entropy;
  auto loss = [&]() {
    LogSoftmax<double>(logits, &logp, &scratch);
    Entropy<double>(logp, &entropy);
    double l = 0;
    for (int i = 0; i < n; ++i) l += g_logp(i) * logp(i, actions(i)) + g_ent(i) * entropy(i);
    return l;
  };
  // WHEN differentiated
  loss();
  MatrixXd dlogits;
  CategoricalBackward<double>(logp, actions, entropy, g_logp, g_ent, &dlogits);
  const VectorXd numeric = NumericGradient(loss, logits.data(), n * k);
  // THEN both agree, and the probabilities are normalised
  EXPECT_LT(MaxRelativeError(dlogits.reshaped(), numeric), kTolerance);
  EXPECT_NEAR((logp.array().exp().rowwise().sum() - 1.0).abs().maxCoeff(), 0.0, 1e-12);
}

struct PpoCase {
  std::string name;
  bool recurrent, separate;
  float clip_value;
  bool normalize;
  bool masked = false;  // invalid-action masking on (needs the 8 obstacle-flag inputs)
  bool imitation = false;  // the imitation term, teacher one-hots in inputs 9..16
  // ... as labels with soft targets (learner.imitation_temperature), some of
  // whose mass is on masked moves (left out and renormalised)
  bool soft = false;
};

void PrintTo(const PpoCase& c, std::ostream* os) { *os << c.name; }

class PpoGradcheck : public ::testing::TestWithParam<PpoCase> {};

TEST_P(PpoGradcheck, FullLossMatchesFiniteDifferences) {
  // GIVEN a small network with random parameters and a minibatch of 3 x 5 steps
  // with an episode start inside a sequence, tail padding and a crashed sample
  const PpoCase& pc = GetParam();
  // 8 obstacle flags + 1 with masking; + 8 teacher inputs at 9 with imitation
  const int obs_dim = pc.imitation ? 17 : (pc.masked ? 9 : 4);
  NetConfig config{.obs_dim = obs_dim,
                   .lstm_hidden = 5,
                   .head_hidden = 6,
                   .actions = 8,
                   .recurrent = pc.recurrent,
                   .separate_critic_lstm = pc.separate,
                   .mask_blocked_actions = pc.masked};
  NetworkT<double> net(config);
  std::mt19937_64 rng(5);
  net.param_vector() = Uniform(static_cast<int>(net.num_params()), 1, &rng, 0.6);
  SequenceBatchT<double> b;
  const int n_seq = 3, len = 5, rows = n_seq * len;
  b.Resize(config, n_seq, len);
  b.obs = Uniform(rows, config.obs_dim, &rng);
  b.mask.setOnes();
  b.mask(4 * n_seq + 2) = b.mask(3 * n_seq + 2) = 0;  // padding at the end of sequence 2
  b.mask(1 * n_seq + 0) = 0;                          // a crashed sample
  b.episode_start(2 * n_seq + 1) = 1;
  if (pc.recurrent) {
    b.h0 = Uniform(n_seq, config.lstm_hidden, &rng);
    b.c0 = Uniform(n_seq, config.lstm_hidden, &rng);
  }
  if (pc.separate) {
    b.critic_h0 = Uniform(n_seq, config.lstm_hidden, &rng);
    b.critic_c0 = Uniform(n_seq, config.lstm_hidden, &rng);
  }
  for (int i = 0; i < rows; ++i) b.actions(i) = (i * 5 + 3) % config.actions;
  if (pc.masked) {
    // Obstacle flags with 2..3 blocked moves per row; the taken action is an open one.
    for (int i = 0; i < rows; ++i) {
      for (int k = 0; k < 8; ++k) b.obs(i, k) = (i + k) % 4 == 0 ? 1.0 : 0.0;
      const auto blocked = BlockedMoves([&](int k) { return b.obs(i, k); });
      while (blocked[b.actions(i)]) b.actions(i) = (b.actions(i) + 1) % 8;
    }
  }
  // Teacher moves: none on every 5th row, on the others a one-hot that the
  // obstacle flags sometimes block (no label then).
  int want_labelled = 0, blocked_teachers = 0;
  if (pc.imitation) {
    for (int i = 0; i < rows; ++i) {
      for (int k = 0; k < 8; ++k) b.obs(i, 9 + k) = 0.0;
      if (i % 5 == 4) continue;
      const int a = i % 3 == 0 ? (4 - i % 4) % 4 : (i * 3 + 1) % 8;  // flagged when masked
      b.obs(i, 9 + a) = 1.0;
      const bool blocked = BlockedMoves([&](int k) { return b.obs(i, k); })[size_t(a)];
      blocked_teachers += blocked && b.mask(i) != 0;
      want_labelled += !blocked && b.mask(i) != 0;
    }
  }
  if (pc.soft) {
    b.teacher_target.setZero(rows, 8);
    for (int i = 0; i < rows; ++i) {
      b.teacher(i) = TeacherAction(b, i, 9);
      for (int k = 0; k < 8; ++k) b.teacher_target(i, k) = (i + 3 * k) % 4 == 0 ? 0.0 : 0.1 + k;
      b.teacher_target.row(i) /= b.teacher_target.row(i).sum();
    }
  }
  b.advantages = Uniform(rows, 1, &rng, 2.0);
  b.returns = Uniform(rows, 1, &rng, 2.0);
  // Old log-probs and values offset from the current ones, away from the clip
  // kinks (ratio 0.8 / 1.2, |V - old_V| = clip_value), so that the loss is
  // smooth at this point but both clipped and unclipped samples occur.
  PpoWorkspaceT<double> ws;
  ForwardSequences(net, b, &ws);
  if (pc.masked) {  // the mask is really on: some logits of this batch are masked
    EXPECT_EQ(ws.logits().minCoeff(), kMaskedLogit);
  }
  MatrixXd logp;
  VectorXd scratch;
  LogSoftmax<double>(ws.logits(), &logp, &scratch);
  const double logp_offsets[] = {-0.5, -0.1, 0.08, 0.4};
  const double value_offsets[] = {-0.3, 0.05, 0.25, -0.02};
  for (int i = 0; i < rows; ++i) {
    b.old_logp(i) = logp(i, b.actions(i)) + logp_offsets[i % 4];
    b.old_values(i) = ws.values()(i) + value_offsets[i % 4];
  }
  const PpoHyper hyper{.clip = 0.2f,
                       .value_coef = 0.5f,
                       .entropy_coef = 0.05f,
                       .normalize_advantage = pc.normalize,
                       .clip_value = pc.clip_value,
                       .imitation_coef = pc.imitation ? 0.7f : 0.0f,
                       .teacher_obs_col = pc.imitation ? 9 : -1,
                       .teacher_labels = pc.soft,
                       .soft_teacher_targets = pc.soft};
  VectorXd analytic(net.num_params()), scratch_grad(net.num_params());
  // WHEN the loss is differentiated analytically and numerically
  const LossStats stats = ComputePpoGradient(net, b, hyper, &ws, analytic.data());
  auto loss = [&]() { return ComputePpoGradient(net, b, hyper, &ws, scratch_grad.data()).loss; };
  const VectorXd numeric = NumericGradient(loss, net.params(), static_cast<int>(net.num_params()));
  // THEN they agree, with clipped samples present
  EXPECT_EQ(stats.n_valid, rows - 3);
  EXPECT_GT(stats.clip_fraction, 0.0);
  EXPECT_GT(analytic.norm(), 1e-3);
  if (pc.imitation) {  // labels are there, and some were skipped as blocked
    EXPECT_EQ(stats.n_labelled, want_labelled);
    EXPECT_GT(want_labelled, 3);
    if (pc.masked) {
      EXPECT_GT(blocked_teachers, 0);
    }
    EXPECT_GT(stats.imitation_loss, 0.0);
  }
  if (pc.soft) {  // the soft targets are what was differentiated, not the one-hots
    PpoHyper hard = hyper;
    hard.soft_teacher_targets = false;
    EXPECT_NE(ComputePpoGradient(net, b, hard, &ws, scratch_grad.data()).imitation_loss,
              stats.imitation_loss);
  }
  EXPECT_LT(MaxRelativeError(analytic, numeric), kTolerance) << pc.name;
}

INSTANTIATE_TEST_SUITE_P(
    Variants, PpoGradcheck,
    ::testing::Values(PpoCase{"shared_lstm", true, false, 0.0f, true},
                      PpoCase{"separate_critic_lstm", true, true, 0.1f, true},
                      PpoCase{"feed_forward", false, false, 0.1f, false},
                      PpoCase{"masked_actions", true, false, 0.0f, true, true},
                      PpoCase{"imitation_masked", true, false, 0.1f, true, true, true},
                      PpoCase{"imitation_unmasked", true, true, 0.0f, true, false, true},
                      PpoCase{"imitation_soft_masked", true, false, 0.1f, true, true, true, true}),
    [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace uavloc::nn
