// The network's layout and init, Network::Step against the training forward
// pass, and the PPO loss statistics and masking contract.
#include "common/nn/ppo_loss.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/nn/categorical.h"

namespace uavloc::nn {
namespace {

struct Variant {
  std::string name;
  bool recurrent, separate;
};
const Variant kVariants[] = {{"shared_lstm", true, false},
                             {"separate_critic_lstm", true, true},
                             {"feed_forward", false, false}};

NetConfig SmallConfig(const Variant& v) {
  return {.obs_dim = 17,
          .lstm_hidden = 24,
          .head_hidden = 16,
          .actions = 8,
          .recurrent = v.recurrent,
          .separate_critic_lstm = v.separate};
}

// A batch of n_seq x len random steps: an episode start inside sequence 0,
// tail padding in the last sequence (from step len - 3 on) and one crashed
// (masked) sample in sequence 1 followed by a reset.
SequenceBatch RandomBatch(const NetConfig& config, int n_seq, int len, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  auto fill = [&](auto* m) {
    for (Eigen::Index i = 0; i < m->size(); ++i) m->data()[i] = u(rng);
  };
  SequenceBatch b;
  b.Resize(config, n_seq, len);
  fill(&b.obs), fill(&b.h0), fill(&b.c0), fill(&b.critic_h0), fill(&b.critic_c0);
  fill(&b.old_logp), fill(&b.old_values), fill(&b.advantages), fill(&b.returns);
  b.old_logp.array() = b.old_logp.array() * 0.3f - std::log(8.0f);
  b.mask.setOnes();
  for (int t = len - 3; t < len; ++t) b.mask(t * n_seq + n_seq - 1) = 0;
  b.mask(2 * n_seq + 1) = 0;
  b.episode_start(3 * n_seq + 1) = 1;
  b.episode_start(len / 2 * n_seq) = 1;
  for (int i = 0; i < b.rows(); ++i) b.actions(i) = static_cast<int>(rng() % 8);
  return b;
}

TEST(Network, ParametersAreOneContiguousNamedVector) {
  // GIVEN the default architecture (obs 17, LSTM 256, heads 64)
  Network net({.obs_dim = 17});
  // THEN the tensors tile the flat vector in order, with torch-style shapes
  int64_t offset = 0;
  for (const ParamSpec& p : net.Parameters()) {
    EXPECT_EQ(p.offset, offset) << p.name;
    offset += p.size();
  }
  EXPECT_EQ(offset, net.num_params());
  const int64_t lstm = 17 * 1024 + 256 * 1024 + 1024;
  const int64_t actor = 256 * 64 + 64 + 64 * 64 + 64 + 64 * 8 + 8;
  const int64_t critic = 256 * 64 + 64 + 64 * 64 + 64 + 64 + 1;
  EXPECT_EQ(net.num_params(), lstm + actor + critic);
  EXPECT_EQ(net.ParameterNames().front(), "lstm.weight_ih");
  EXPECT_EQ(net.ParameterShapes().front(), (std::vector<int>{1024, 17}));
  EXPECT_EQ(net.ParameterNames().back(), "critic.2.bias");
}

TEST(Network, InitIsSeededOrthogonalWithSb3Gains) {
  // GIVEN two networks initialised from the same seed
  Network a({.obs_dim = 17, .lstm_hidden = 32, .separate_critic_lstm = true});
  Network b(a.config());
  std::mt19937_64 r1(11), r2(11);
  a.Init(&r1);
  b.Init(&r2);
  // THEN they are identical, biases are zero and each weight is orthogonal
  // with its gain (rows or columns orthonormal, times the gain)
  EXPECT_TRUE(a.param_vector() == b.param_vector());
  for (const ParamSpec& p : a.Parameters()) {
    const Eigen::Map<const Eigen::MatrixXf> w(a.params() + p.offset, p.rows, p.cols);
    if (p.shape.size() == 1) {
      EXPECT_EQ(w.cwiseAbs().maxCoeff(), 0.0f) << p.name;
      continue;
    }
    const double gain = p.name == "actor.2.weight"                 ? 0.01
                        : p.name == "critic.2.weight"              ? 1.0
                        : p.name.find("lstm") != std::string::npos ? 1.0
                                                                   : std::sqrt(2.0);
    const Eigen::MatrixXd wd = w.cast<double>() / gain;
    const Eigen::MatrixXd gram = p.rows >= p.cols ? Eigen::MatrixXd(wd.transpose() * wd)
                                                  : Eigen::MatrixXd(wd * wd.transpose());
    EXPECT_LT((gram - Eigen::MatrixXd::Identity(gram.rows(), gram.cols())).norm(), 1e-4) << p.name;
  }
}

TEST(Network, StepMatchesTheSequenceForwardPass) {
  for (const Variant& v : kVariants) {
    // GIVEN an initialised network and a batch with episode starts
    const NetConfig config = SmallConfig(v);
    Network net(config);
    std::mt19937_64 rng(21);
    net.Init(&rng);
    net.param_vector() += Eigen::VectorXf::Random(net.num_params()) * 0.2f;  // non-trivial outputs
    const int n_seq = 4, len = 9;
    const SequenceBatch b = RandomBatch(config, n_seq, len, 5);
    PpoWorkspace ws;
    ForwardSequences(net, b, &ws);
    // WHEN the same steps are rolled out one at a time, resetting on episode start
    RecurrentState state;
    state.Resize(config, n_seq);
    if (v.recurrent) state.h = b.h0, state.c = b.c0;
    if (v.separate) state.critic_h = b.critic_h0, state.critic_c = b.critic_c0;
    Eigen::MatrixXf logits;
    Eigen::VectorXf values;
    std::vector<uint8_t> starts(n_seq);
    for (int t = 0; t < len; ++t) {
      for (int s = 0; s < n_seq; ++s) starts[s] = b.episode_start(t * n_seq + s) != 0;
      state.ResetRows(starts);
      net.Step(b.obs.middleRows(t * n_seq, n_seq), &state, &logits, &values);
      // THEN logits and values equal the training forward pass
      const float dl = (logits - ws.logits().middleRows(t * n_seq, n_seq)).cwiseAbs().maxCoeff();
      const float dv = (values - ws.values().segment(t * n_seq, n_seq)).cwiseAbs().maxCoeff();
      EXPECT_LT(dl, 1e-5f) << v.name << " t=" << t;
      EXPECT_LT(dv, 1e-5f) << v.name << " t=" << t;
    }
    // AND the row-major entry point gives the same result
    const Eigen::Matrix<float, -1, -1, Eigen::RowMajor> rows = b.obs.topRows(n_seq);
    RecurrentState s1, s2;
    s1.Resize(config, n_seq), s2.Resize(config, n_seq);
    Eigen::MatrixXf l2;
    Eigen::VectorXf v2;
    net.Step(b.obs.topRows(n_seq), &s1, &logits, &values);
    net.StepRows(rows.data(), n_seq, &s2, &l2, &v2);
    EXPECT_TRUE(logits == l2 && values == v2) << v.name;
  }
}

TEST(PpoLoss, MaskedSamplesContributeExactlyZeroGradient) {
  for (const Variant& v : kVariants) {
    // GIVEN a batch and its gradient
    const NetConfig config = SmallConfig(v);
    Network net(config);
    std::mt19937_64 rng(31);
    net.Init(&rng);
    const int n_seq = 3, len = 8;
    SequenceBatch b = RandomBatch(config, n_seq, len, 9);
    const PpoHyper hyper{.clip_value = 0.2f};
    PpoWorkspace ws;
    Eigen::VectorXf g1(net.num_params()), g2(net.num_params());
    const LossStats s1 = ComputePpoGradient(net, b, hyper, &ws, g1.data());
    // WHEN everything of the masked samples changes (garbage actions included),
    // and the observations of the tail padding too
    for (int i = 0; i < b.rows(); ++i) {
      if (b.mask(i) != 0) continue;
      b.actions(i) = i % 2 ? -7 : 99;
      b.old_logp(i) = 3.0f, b.old_values(i) = -40.0f, b.advantages(i) = 1e3f, b.returns(i) = 7.0f;
      const bool tail = i % n_seq == n_seq - 1 && i / n_seq >= len - 3;
      if (tail || !v.recurrent) b.obs.row(i).setConstant(5.0f);
    }
    const LossStats s2 = ComputePpoGradient(net, b, hyper, &ws, g2.data());
    // THEN the gradient and the statistics are bit-identical
    EXPECT_EQ(s2.n_valid, b.rows() - 4) << v.name;
    EXPECT_TRUE(g1 == g2) << v.name << " max diff " << (g1 - g2).cwiseAbs().maxCoeff();
    EXPECT_EQ(s1.loss, s2.loss) << v.name;
    EXPECT_EQ(s1.approx_kl, s2.approx_kl) << v.name;
  }
}

TEST(PpoLoss, StatisticsAtTheOldPolicy) {
  // GIVEN old_logp equal to the current log-probabilities (ratio 1)
  const NetConfig config = SmallConfig(kVariants[0]);
  Network net(config);
  std::mt19937_64 rng(41);
  net.Init(&rng);
  SequenceBatch b = RandomBatch(config, 4, 6, 3);
  PpoWorkspace ws;
  ForwardSequences(net, b, &ws);
  Eigen::MatrixXf logp;
  Eigen::VectorXf scratch;
  LogSoftmax<float>(ws.logits(), &logp, &scratch);
  double mse = 0;
  int n = 0;
  for (int i = 0; i < b.rows(); ++i) {
    b.old_logp(i) = logp(i, b.actions(i));
    if (b.mask(i) == 0) continue;
    mse += std::pow(ws.values()(i) - b.returns(i), 2);
    ++n;
  }
  Eigen::VectorXf grad(net.num_params());
  // WHEN the loss is evaluated
  const LossStats s = ComputePpoGradient(net, b, PpoHyper{}, &ws, grad.data());
  // THEN nothing is clipped, KL is 0, the normalised advantages average to 0,
  // the entropy is ~log 8 (policy output gain 0.01) and the value loss is the MSE
  EXPECT_EQ(s.n_valid, n);
  EXPECT_EQ(s.clip_fraction, 0.0);
  EXPECT_NEAR(s.approx_kl, 0.0, 1e-7);
  EXPECT_NEAR(s.policy_loss, 0.0, 1e-6);
  EXPECT_NEAR(s.entropy, std::log(8.0), 1e-3);
  EXPECT_NEAR(s.value_loss, mse / n, 1e-5);
  EXPECT_NEAR(s.loss, s.policy_loss + 0.5 * s.value_loss - 0.01 * s.entropy, 1e-6);
  EXPECT_TRUE(grad.allFinite());
}

TEST(PpoLoss, NoValidSampleGivesZeroGradient) {
  const NetConfig config = SmallConfig(kVariants[1]);
  Network net(config);
  std::mt19937_64 rng(51);
  net.Init(&rng);
  SequenceBatch b = RandomBatch(config, 2, 4, 4);
  b.mask.setZero();
  PpoWorkspace ws;
  Eigen::VectorXf grad = Eigen::VectorXf::Constant(net.num_params(), 1.0f);
  const LossStats s = ComputePpoGradient(net, b, PpoHyper{}, &ws, grad.data());
  EXPECT_EQ(s.n_valid, 0);
  EXPECT_EQ(grad.cwiseAbs().maxCoeff(), 0.0f);
}

TEST(PpoLoss, FloatGradientAgreesWithDouble) {
  for (const Variant& v : kVariants) {
    // GIVEN the same network and batch in float and in double
    const NetConfig config = SmallConfig(v);
    Network net(config);
    std::mt19937_64 rng(61);
    net.Init(&rng);
    const SequenceBatch b = RandomBatch(config, 3, 7, 6);
    SequenceBatchT<double> bd;
    bd.Resize(config, b.n_seq, b.seq_len);
    bd.obs = b.obs.cast<double>(), bd.mask = b.mask.cast<double>();
    bd.episode_start = b.episode_start.cast<double>();
    bd.h0 = b.h0.cast<double>(), bd.c0 = b.c0.cast<double>();
    bd.critic_h0 = b.critic_h0.cast<double>(), bd.critic_c0 = b.critic_c0.cast<double>();
    bd.actions = b.actions, bd.old_logp = b.old_logp.cast<double>();
    bd.old_values = b.old_values.cast<double>(), bd.advantages = b.advantages.cast<double>();
    bd.returns = b.returns.cast<double>();
    const NetworkT<double> netd = net.Cast<double>();
    // WHEN both gradients are computed
    PpoWorkspace ws;
    PpoWorkspaceT<double> wsd;
    Eigen::VectorXf g(net.num_params());
    Eigen::VectorXd gd(net.num_params());
    const LossStats s = ComputePpoGradient(net, b, PpoHyper{}, &ws, g.data());
    const LossStats sd = ComputePpoGradient(netd, bd, PpoHyper{}, &wsd, gd.data());
    // THEN they agree to float precision
    EXPECT_NEAR(s.loss, sd.loss, 1e-5) << v.name;
    EXPECT_LT((g.cast<double>() - gd).norm() / gd.norm(), 1e-4) << v.name;
  }
}

TEST(PpoLoss, RejectsMismatchedBatches) {
  struct Case {
    std::string field;
    std::function<void(SequenceBatch*)> break_it;
  };
  const Case cases[] = {
      {"obs", [](SequenceBatch* b) { b->obs.resize(b->obs.rows(), 16); }},
      {"mask", [](SequenceBatch* b) { b->mask.resize(3); }},
      {"h0", [](SequenceBatch* b) { b->h0.resize(1, 24); }},
      {"critic_c0", [](SequenceBatch* b) { b->critic_c0.resize(0, 0); }},
      {"returns", [](SequenceBatch* b) { b->returns.resize(0); }},
      {"actions[", [](SequenceBatch* b) { b->actions(0) = 8; }},
  };
  const NetConfig config = SmallConfig(kVariants[1]);
  Network net(config);
  PpoWorkspace ws;
  Eigen::VectorXf grad(net.num_params());
  for (const Case& c : cases) {
    // GIVEN a batch with one bad field WHEN the gradient is asked for
    SequenceBatch b = RandomBatch(config, 3, 4, 8);
    c.break_it(&b);
    // THEN std::invalid_argument names it
    try {
      ComputePpoGradient(net, b, PpoHyper{}, &ws, grad.data());
      ADD_FAILURE() << "no exception for " << c.field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(c.field), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace uavloc::nn
