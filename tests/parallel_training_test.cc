// Parallel in-process training (learner.threads, learner.parallel_parts): the
// pool runs every index once and survives many loops; a minibatch's gradient
// in parts is the whole minibatch's; and training gives the same weights, bit
// for bit, run after run and for every thread count.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include "common/config.h"
#include "common/nn/ppo_loss.h"
#include "common/thread_pool.h"
#include "trainer/ppo_trainer.h"

namespace uavloc {
namespace {

TEST(ThreadPool, RunsEveryIndexOnceOverManyLoops) {
  // GIVEN a pool of 3 threads
  ThreadPool pool(3);
  EXPECT_EQ(pool.threads(), 3);
  std::vector<std::atomic<int>> hits(37);
  // WHEN thousands of loops of various sizes run on it (each a wake-up)
  int64_t expected = 0;
  for (int loop = 0; loop < 3000; ++loop) {
    const int n = loop % 38;
    pool.ParallelFor(n, [&](int i) { hits[size_t(i)].fetch_add(1); });
    expected += n;
  }
  // THEN every index of every loop ran exactly once
  int64_t total = 0;
  for (int i = 0; i < 37; ++i) {
    int want = 0;
    for (int loop = 0; loop < 3000; ++loop) want += loop % 38 > i;
    EXPECT_EQ(hits[size_t(i)].load(), want) << "index " << i;
    total += hits[size_t(i)].load();
  }
  EXPECT_EQ(total, expected);
}

TEST(ThreadPool, RethrowsTheFirstErrorAndStaysUsable) {
  ThreadPool pool(2);
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.ParallelFor(8,
                                [&](int i) {
                                  ran.fetch_add(1);
                                  if (i == 5) throw std::runtime_error("index 5");
                                }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 8);  // the other indices still ran
  pool.ParallelFor(4, [&](int) { ran.fetch_add(1); });
  EXPECT_EQ(ran.load(), 12);
  EXPECT_EQ(ThreadPool::Resolve(5), 5);
  EXPECT_GE(ThreadPool::Resolve(0), 1);  // 0 = hardware_concurrency
}

// GIVEN a random minibatch cut into consecutive slices of sequences, WHEN each
// slice's gradient is taken with the minibatch's norm and the results summed,
// THEN they equal the gradient of the whole minibatch (double precision),
// also with the imitation term (its labelled count is the minibatch's too).
void ExpectPartsSumToTheWhole(const nn::PpoHyper& hyper) {
  const nn::NetConfig config{.obs_dim = 17, .lstm_hidden = 12, .head_hidden = 8};
  const nn::NetworkT<double> net = [&] {
    nn::Network f(config);
    std::mt19937_64 rng(3);
    f.Init(&rng);
    return f.Cast<double>();
  }();
  const int n_seq = 5, len = 6;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  nn::SequenceBatchT<double> whole;
  whole.Resize(config, n_seq, len);
  for (auto* m : {&whole.obs, &whole.h0, &whole.c0}) m->setRandom();
  for (auto* v : {&whole.old_logp, &whole.old_values, &whole.advantages, &whole.returns})
    for (Eigen::Index i = 0; i < v->size(); ++i) (*v)(i) = u(rng);
  whole.old_logp.array() = whole.old_logp.array() * 0.3 - std::log(8.0);
  whole.mask.setOnes();
  whole.mask(7) = 0, whole.episode_start(12) = 1;
  for (int i = 0; i < whole.rows(); ++i) whole.actions(i) = int(rng() % 8);
  // Teacher one-hots in inputs 9..16 on two rows of three; unlabelled with
  // teacher_obs_col -1, where they are just inputs.
  whole.obs.rightCols(8).setZero();
  for (int i = 0; i < whole.rows(); ++i)
    if (i % 3 != 2) whole.obs(i, 9 + int(rng() % 8)) = 1;
  // Slices {0, 1}, {2, 3, 4} of the sequences, time-major like Rollout::Gather.
  std::vector<nn::SequenceBatchT<double>> parts(2);
  const int cut[] = {0, 2, n_seq};
  for (int p = 0; p < 2; ++p) {
    const int n = cut[p + 1] - cut[p];
    parts[p].Resize(config, n, len);
    for (int s = 0; s < n; ++s) {
      parts[p].h0.row(s) = whole.h0.row(cut[p] + s);
      parts[p].c0.row(s) = whole.c0.row(cut[p] + s);
      for (int t = 0; t < len; ++t) {
        const int src = t * n_seq + cut[p] + s, dst = t * n + s;
        parts[p].obs.row(dst) = whole.obs.row(src);
        parts[p].mask(dst) = whole.mask(src);
        parts[p].episode_start(dst) = whole.episode_start(src);
        parts[p].actions(dst) = whole.actions(src);
        parts[p].old_logp(dst) = whole.old_logp(src);
        parts[p].old_values(dst) = whole.old_values(src);
        parts[p].advantages(dst) = whole.advantages(src);
        parts[p].returns(dst) = whole.returns(src);
      }
    }
  }
  nn::PpoWorkspaceT<double> ws;
  Eigen::VectorXd g_whole(net.num_params()), g_part(net.num_params()), g_sum(net.num_params());
  const nn::LossStats s_whole = nn::ComputePpoGradient(net, whole, hyper, &ws, g_whole.data());
  const nn::SequenceBatchT<double>* ptrs[] = {&parts[0], &parts[1]};
  const nn::MinibatchNorm norm = nn::MinibatchNormOf<double>(ptrs, hyper);
  EXPECT_EQ(norm.n_valid, s_whole.n_valid);
  EXPECT_EQ(norm.n_labelled, s_whole.n_labelled);
  if (hyper.teacher_obs_col >= 0) {
    EXPECT_GT(norm.n_labelled, 5);
  }
  g_sum.setZero();
  double loss = 0, imitation = 0, agreement = 0;
  for (const auto& part : parts) {
    const nn::LossStats s = nn::ComputePpoGradient(net, part, hyper, &ws, g_part.data(), &norm);
    loss += s.loss, imitation += s.imitation_loss, agreement += s.teacher_agreement;
    g_sum += g_part;
  }
  EXPECT_NEAR(loss, s_whole.loss, 1e-12);
  EXPECT_NEAR(imitation, s_whole.imitation_loss, 1e-12);
  EXPECT_NEAR(agreement, s_whole.teacher_agreement, 1e-12);
  EXPECT_LT((g_sum - g_whole).norm(), 1e-12 * g_whole.norm());
}

TEST(PpoLoss, PartsWithTheMinibatchNormSumToTheWholeGradient) {
  ExpectPartsSumToTheWhole(nn::PpoHyper{});
}

TEST(PpoLoss, PartsSumToTheWholeGradientWithImitation) {
  ExpectPartsSumToTheWhole(nn::PpoHyper{.imitation_coef = 0.5f, .teacher_obs_col = 9});
}

proto::Config Tiny(const std::string& name, int threads, std::vector<std::string> more = {}) {
  std::vector<std::string> o = {
      "topology.envs_per_world=6", "learner.rollout_steps=16",
      "learner.seq_len=8",         "learner.epochs=2",
      "learner.minibatches=2",     "learner.lstm_hidden=16",
      "learner.head_hidden=8",     "learner.total_env_steps=288",
      "learner.parallel_parts=3",  "logging.checkpoint_every_env_steps=0",
      "eval.every_env_steps=0",    "eval.max_scenarios=1",
      "env.train_layout_pool=4",   "env.train_max_rows=24",
      "env.train_max_cols=32",
      "env.max_steps=40",  // episodes end (and reset) inside a rollout
      "logging.quiet=true",        "logging.run_dir=" + ::testing::TempDir(),
      "logging.run_name=" + name,  "learner.threads=" + std::to_string(threads)};
  o.insert(o.end(), more.begin(), more.end());
  return LoadConfig("", o);
}

std::vector<float> TrainedWeights(const proto::Config& config) {
  PpoTrainer t(config, "");
  t.Run();
  const auto& p = t.network().param_vector();
  return {p.data(), p.data() + p.size()};
}

bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Table-driven: one drone; two drones sharing maps; the belief inputs of
// single.textproto (the costliest per-env work).
struct TrainCase {
  const char* name;
  std::vector<std::string> overrides;
};
const TrainCase kCases[] = {
    {"one_drone", {}},
    {"two_drones", {"topology.drones_per_world=2"}},
    {"belief_inputs", {"env.coverage_inputs=true", "env.belief_inputs=true"}},
};

// GIVEN a seed and a thread count, WHEN training twice for 3 updates,
// THEN the weights are bit-identical.
TEST(ParallelTraining, SameSeedSameThreadsSameWeights) {
  for (const TrainCase& s : kCases) {
    const auto a = TrainedWeights(Tiny(std::string(s.name) + "_a", 2, s.overrides));
    const auto b = TrainedWeights(Tiny(std::string(s.name) + "_b", 2, s.overrides));
    EXPECT_TRUE(SameBits(a, b)) << s.name;
  }
}

// GIVEN a seed and learner.parallel_parts, WHEN training with 1, 2, 3 and 4
// threads, THEN the weights are bit-identical: the thread count changes speed
// only. (parallel_parts 3 leaves a thread idle at 4 and one busy twice at 2.)
TEST(ParallelTraining, WeightsDoNotDependOnTheThreadCount) {
  for (const TrainCase& s : kCases) {
    const auto one = TrainedWeights(Tiny(std::string(s.name) + "_t1", 1, s.overrides));
    for (int threads : {2, 3, 4}) {
      const auto w = TrainedWeights(
          Tiny(std::string(s.name) + "_t" + std::to_string(threads), threads, s.overrides));
      EXPECT_TRUE(SameBits(one, w)) << s.name << ", " << threads << " threads";
    }
  }
}

// GIVEN parallel_parts 1 and 3, THEN both train to nearby weights that still
// differ: the parts are real and change float rounding, nothing else.
TEST(ParallelTraining, PartsChangeRoundingOnly) {
  const auto one = TrainedWeights(Tiny("parts1", 2, {"learner.parallel_parts=1"}));
  const auto three = TrainedWeights(Tiny("parts3", 2));
  ASSERT_EQ(one.size(), three.size());
  double diff = 0, norm = 0;
  for (size_t i = 0; i < one.size(); ++i) {
    ASSERT_TRUE(std::isfinite(three[i]));
    diff += std::abs(one[i] - three[i]), norm += std::abs(one[i]);
  }
  EXPECT_GT(diff, 0);
  EXPECT_LT(diff, 1e-2 * norm);
}

}  // namespace
}  // namespace uavloc
