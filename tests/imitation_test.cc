// The imitation term of the PPO loss (learner.imitation_coef; common/nn/
// ppo_loss.h): which samples carry a teacher label, that the term is
// coef * mean(-log pi(teacher)) with the reported agreement, that a teacher
// column with coefficient 0 leaves the gradient bit for bit, and the linear
// schedule both runtimes derive (agent/learned/drone_steps.h UpdateHyper). Its
// gradient is checked by finite differences in nn_gradcheck_test.cc, the
// parts-sum property in parallel_training_test.cc.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>

#include "agent/learned/drone_steps.h"
#include "common/config.h"
#include "common/nn/action_mask.h"
#include "common/nn/categorical.h"
#include "common/nn/ppo_loss.h"

namespace uavloc::nn {
namespace {

constexpr int kCol = 9;  // teacher one-hots in inputs 9..16 of 17

// A masked recurrent net and a random 4 x 6 batch whose obstacle flags block
// a few moves, with a teacher one-hot on most rows.
struct Fixture {
  NetConfig config{
      .obs_dim = 17, .lstm_hidden = 16, .head_hidden = 8, .mask_blocked_actions = true};
  Network net{config};
  SequenceBatch b;
  Fixture() {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    auto fill = [&](auto* m, float scale) {
      for (Eigen::Index i = 0; i < m->size(); ++i) m->data()[i] += scale * u(rng);
    };
    net.Init(&rng);
    fill(&net.param_vector(), 0.3f);  // away from the near-uniform init
    b.Resize(config, 4, 6);
    fill(&b.obs, 1.f), fill(&b.advantages, 1.f), fill(&b.returns, 1.f), fill(&b.old_values, 1.f);
    b.old_logp.setConstant(-std::log(8.0f));
    b.mask.setOnes();
    b.mask(5) = b.mask(17) = 0;
    for (int i = 0; i < b.rows(); ++i) {
      for (int k = 0; k < 8; ++k) b.obs(i, k) = (i + 2 * k) % 7 == 0 ? 1.f : 0.f;
      for (int k = 0; k < 8; ++k) b.obs(i, kCol + k) = 0.f;
      if (i % 4 != 3) b.obs(i, kCol + int(rng() % 8)) = 1.f;  // every 4th: no decision
      b.actions(i) = int(rng() % 8);
      while (BlockedMoves([&](int k) { return b.obs(i, k); })[size_t(b.actions(i))])
        b.actions(i) = (b.actions(i) + 1) % 8;
    }
  }
  LossStats Loss(const PpoHyper& h, std::vector<float>* grad) {
    grad->resize(size_t(net.num_params()));
    return ComputePpoGradient(net, b, h, &ws, grad->data());
  }
  PpoWorkspace ws;
};

// GIVEN rows without a decision, padding and a teacher move into an obstacle,
// THEN exactly the valid rows with an open teacher move are labelled.
TEST(Imitation, LabelsOnlyValidDecidedOpenMoves) {
  Fixture f;
  SequenceBatch& b = f.b;
  b.obs.row(0).setZero();
  b.obs(0, kCol + 2) = 1;  // E, open
  EXPECT_EQ(TeacherAction(b, 0, kCol), 2);
  EXPECT_EQ(TeacherAction(b, 0, -1), -1);  // no teacher columns
  b.obs(0, 2) = 1;                         // an obstacle at E
  EXPECT_EQ(TeacherAction(b, 0, kCol), -1);
  b.obs(0, kCol + 2) = 0, b.obs(0, kCol + 3) = 1;  // SE beside one obstacle: open
  EXPECT_EQ(TeacherAction(b, 0, kCol), 3);
  b.obs(0, 4) = 1;  // and one at S: SE crashes (the world's diagonal rule)
  EXPECT_EQ(TeacherAction(b, 0, kCol), -1);
  b.obs.row(1).setZero();  // no decision: all 0
  EXPECT_EQ(TeacherAction(b, 1, kCol), -1);
  b.obs(1, kCol + 5) = 1;
  EXPECT_EQ(TeacherAction(b, 1, kCol), 5);
  b.mask(1) = 0;  // padding
  EXPECT_EQ(TeacherAction(b, 1, kCol), -1);
}

// GIVEN a minibatch with labels, WHEN the loss is taken with the teacher
// columns at coefficients 0 and 0.7 and without them,
// THEN the term adds 0.7 * mean(-log pi(teacher)), agreement is the share of
// labelled rows whose argmax is the teacher, and coefficient 0 changes no bit.
TEST(Imitation, TermIsTheCoefTimesTheMeanNegLogProbOfTheTeacher) {
  Fixture f;
  std::vector<float> g_off, g_zero, g_on;
  const LossStats off = f.Loss(PpoHyper{}, &g_off);
  const LossStats zero = f.Loss(PpoHyper{.teacher_obs_col = kCol}, &g_zero);
  const LossStats on = f.Loss(PpoHyper{.imitation_coef = 0.7f, .teacher_obs_col = kCol}, &g_on);
  Eigen::MatrixXf logp;
  Eigen::VectorXf scratch;
  LogSoftmax<float>(f.ws.logits(), &logp, &scratch);
  int labelled = 0, agree = 0;
  double nll = 0;
  for (int i = 0; i < f.b.rows(); ++i) {
    const int a = TeacherAction(f.b, i, kCol);
    if (a < 0) continue;
    ++labelled;
    nll -= logp(i, a);
    Eigen::Index best;
    f.ws.logits().row(i).maxCoeff(&best);
    agree += best == a;
  }
  ASSERT_GT(labelled, 8);
  ASSERT_LT(labelled, on.n_valid);  // some valid rows carry no label
  EXPECT_EQ(on.n_labelled, labelled);
  EXPECT_NEAR(on.imitation_loss, nll / labelled, 1e-5);
  EXPECT_NEAR(on.teacher_agreement, double(agree) / labelled, 1e-12);
  EXPECT_NEAR(on.loss - zero.loss, 0.7 * on.imitation_loss, 1e-5);
  EXPECT_EQ(zero.imitation_loss, on.imitation_loss);  // reported without training it
  EXPECT_EQ(off.n_labelled, 0);
  EXPECT_EQ(off.loss, zero.loss);
  EXPECT_EQ(0, std::memcmp(g_off.data(), g_zero.data(), g_off.size() * sizeof(float)));
  EXPECT_NE(0, std::memcmp(g_off.data(), g_on.data(), g_off.size() * sizeof(float)));
}

TEST(Imitation, RejectsATeacherColumnOutsideTheInputs) {
  Fixture f;
  std::vector<float> g;
  try {
    f.Loss(PpoHyper{.imitation_coef = 1, .teacher_obs_col = 10}, &g);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PpoHyper.teacher_obs_col = 10 with 17 inputs"),
              std::string::npos)
        << e.what();
  }
}

// The schedule: the full coefficient at the first update, linear to 0 at
// learner.imitation_env_steps; the teacher columns wherever belief inputs
// are (25, before the neighbour flags of a swarm; 33, the joint ones, with
// learner.imitate_joint_plan) and the option is on; the
// statistics (teacher columns) go on past the schedule's end; none are read
// with the option off, belief inputs or not.
TEST(Imitation, CoefficientDecaysLinearlyOverImitationEnvSteps) {
  const proto::Config c =
      LoadConfig("", {"env.coverage_inputs=true", "env.belief_inputs=true",
                      "learner.imitation_coef=0.8", "learner.imitation_env_steps=1000",
                      "learner.epochs=2", "learner.minibatches=3", "learner.rollout_steps=10",
                      "learner.seq_len=5", "topology.envs_per_world=5", "topology.worlds=2"});
  EXPECT_FLOAT_EQ(UpdateHyper(c, 0).imitation_coef, 0.8f);
  EXPECT_FLOAT_EQ(UpdateHyper(c, 250).imitation_coef, 0.6f);
  EXPECT_FLOAT_EQ(UpdateHyper(c, 900).imitation_coef, 0.08f);
  EXPECT_EQ(UpdateHyper(c, 1000).imitation_coef, 0.f);
  EXPECT_EQ(UpdateHyper(c, 5000).imitation_coef, 0.f);
  EXPECT_EQ(UpdateHyper(c, 0).teacher_obs_col, 25);
  EXPECT_FLOAT_EQ(UpdateHyper(c, 0).clip, c.learner().clip());
  proto::Config swarm = c;
  swarm.mutable_topology()->set_drones_per_world(2);
  EXPECT_EQ(UpdateHyper(swarm, 0).teacher_obs_col, 25);
  // learner.imitate_joint_plan: the joint belief inputs, right after the solo ones.
  swarm.mutable_env()->set_joint_belief_inputs(true);
  EXPECT_EQ(UpdateHyper(swarm, 0).teacher_obs_col, 25);
  swarm.mutable_learner()->set_imitate_joint_plan(true);
  EXPECT_EQ(UpdateHyper(swarm, 0).teacher_obs_col, 33);
  EXPECT_EQ(UpdateHyper(LoadConfig(""), 0).teacher_obs_col, -1);
  EXPECT_EQ(UpdateHyper(LoadConfig(""), 0).imitation_coef, 0.f);
  EXPECT_EQ(UpdateHyper(c, 5000).teacher_obs_col, 25);
  proto::Config off = c;
  off.mutable_learner()->set_imitation_coef(0.f);
  EXPECT_EQ(UpdateHyper(off, 0).teacher_obs_col, -1);
  EXPECT_EQ(UpdateHyper(off, 0).imitation_coef, 0.f);
}

// GIVEN teacher labels beside the observation (learner.imitation_teacher)
// THEN TeacherMove reads them, not the columns, and refuses padding, missing
// and blocked labels; and the loss of labels equal to the columns' one-hots
// is the loss of the columns, bit for bit.
TEST(Imitation, LabelsBesideTheObservationActAsTheTeacherColumns) {
  Fixture f;
  SequenceBatch& b = f.b;
  const PpoHyper cols{.imitation_coef = 0.7f, .teacher_obs_col = kCol};
  PpoHyper labels = cols;
  labels.teacher_labels = true;
  for (int i = 0; i < b.rows(); ++i) b.teacher(i) = TeacherAction(b, i, kCol);
  for (int i = 0; i < b.rows(); ++i) EXPECT_EQ(TeacherMove(b, i, labels), b.teacher(i)) << i;
  std::vector<float> g_cols, g_labels;
  const LossStats a = f.Loss(cols, &g_cols), l = f.Loss(labels, &g_labels);
  EXPECT_EQ(a.n_labelled, l.n_labelled);
  EXPECT_EQ(a.imitation_loss, l.imitation_loss);
  EXPECT_EQ(0, std::memcmp(g_cols.data(), g_labels.data(), g_cols.size() * sizeof(float)));
  // The labels win over the columns, and only open moves of valid rows count.
  b.obs.row(0).setZero();
  b.obs(0, kCol + 2) = 1;  // the columns say E
  b.teacher(0) = 6;        // the label says W
  EXPECT_EQ(TeacherMove(b, 0, labels), 6);
  EXPECT_EQ(TeacherMove(b, 0, cols), 2);
  b.obs(0, 6) = 1;  // an obstacle at W
  EXPECT_EQ(TeacherMove(b, 0, labels), -1);
  b.teacher(0) = -1;
  EXPECT_EQ(TeacherMove(b, 0, labels), -1);
  b.teacher(1) = 0, b.mask(1) = 0;
  EXPECT_EQ(TeacherMove(b, 1, labels), -1);
}

// learner.imitation_teacher: "" or "rollout", only with the term on; it
// switches UpdateHyper to the labels.
TEST(Imitation, TeacherOptionIsValidatedAndSelectsTheLabels) {
  const std::vector<std::string> on = {"env.coverage_inputs=true", "env.belief_inputs=true",
                                       "learner.imitation_coef=1",
                                       "learner.imitation_env_steps=1000"};
  auto with = [&](std::vector<std::string> extra, bool imitation = true) {
    std::vector<std::string> all = imitation ? on : std::vector<std::string>{};
    all.insert(all.end(), extra.begin(), extra.end());
    return LoadConfig("", all);
  };
  EXPECT_FALSE(UpdateHyper(with({}), 0).teacher_labels);
  const PpoHyper h = UpdateHyper(with({"learner.imitation_teacher=rollout"}), 0);
  EXPECT_TRUE(h.teacher_labels);
  EXPECT_FLOAT_EQ(h.imitation_coef, 1.f);
  auto refused = [&](std::vector<std::string> extra, bool imitation, const std::string& want) {
    try {
      with(extra, imitation);
      ADD_FAILURE() << "expected an error naming " << want;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
    }
  };
  refused({"learner.imitation_teacher=oracle"}, true,
          "learner.imitation_teacher = 'oracle' unknown");
  refused({"learner.imitation_teacher=rollout"}, false, "needs learner.imitation_coef > 0");
}

}  // namespace
}  // namespace uavloc::nn
