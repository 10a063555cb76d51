// Soft labels from the `rollout` teacher (learner.imitation_temperature,
// issue 27's fourteenth pass): the rollout prices each move it may make
// (Policy::MoveCosts), the view hands the prices on beside its move, the
// collection turns them into a distribution (SoftTeacherTarget) stored with
// the sample, and the imitation term is the cross-entropy to it. Its
// gradient is checked by finite differences in nn_gradcheck_test.cc
// (imitation_soft_masked).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "agent/learned/drone_steps.h"
#include "agent/view/drone_view.h"
#include "common/config.h"
#include "tests/teacher_fixtures.h"
#include "world/vec_world.h"

namespace uavloc {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

proto::Config SoftConfig() {
  proto::Config c = SmallTeacherConfig();
  c.mutable_learner()->set_imitation_temperature(1.f);
  c.mutable_learner()->set_mask_blocked_actions(true);
  c.mutable_env()->mutable_rollout()->set_min_gain(0);
  ValidateConfig(c, "SoftConfig");
  return c;
}

// The Boltzmann distribution of the costs at temperature T, nothing on an
// unpriced move, and no label where nothing is priced.
TEST(SoftTeacher, TargetIsTheBoltzmannDistributionOfTheCosts) {
  const float costs[kNumActions] = {0.f, 1.f, kInf, 2.f, kInf, kInf, kInf, 0.f};
  float p[kNumActions];
  SoftTeacherTarget(costs, 1.f, p);
  const double z = 2 + std::exp(-1.0) + std::exp(-2.0);
  EXPECT_NEAR(p[0], 1 / z, 1e-6);
  EXPECT_NEAR(p[7], 1 / z, 1e-6);
  EXPECT_NEAR(p[1], std::exp(-1.0) / z, 1e-6);
  EXPECT_NEAR(p[3], std::exp(-2.0) / z, 1e-6);
  EXPECT_EQ(p[2], 0.f);
  SoftTeacherTarget(costs, 0.5f, p);  // colder: sharper
  EXPECT_NEAR(p[1] / p[0], std::exp(-2.0), 1e-6);
  const float shifted[kNumActions] = {5.f, 6.f, kInf, 7.f, kInf, kInf, kInf, 5.f};
  float q[kNumActions];
  SoftTeacherTarget(shifted, 0.5f, q);  // only differences count
  for (int k = 0; k < kNumActions; ++k) EXPECT_NEAR(p[k], q[k], 1e-6) << k;
  const float none[kNumActions] = {kInf, kInf, kInf, kInf, kInf, kInf, kInf, kInf};
  SoftTeacherTarget(none, 1.f, p);
  for (float x : p) EXPECT_EQ(x, 0.f);
  SoftTeacherTarget({}, 1.f, p);
  for (float x : p) EXPECT_EQ(x, 0.f);
}

// GIVEN a view with the rollout teacher, WHEN it observes an episode flown by
// the teacher THEN at every decision the teacher's move costs 0, nothing is
// cheaper, a move into a sensed obstacle is not priced, and on some steps the
// other moves are priced and cost more; a teacher that does not price its
// moves (belief) gives none.
TEST(SoftTeacher, ViewHandsOnTheRolloutsPricesBesideItsMove) {
  const proto::Config c = SoftConfig();
  VecWorld world(c.env(), 1, 1, 77, MakeTrainSource(c.env(), 77));
  world.ResetAll();
  SensorReading r = world.Current(0, 0);
  std::vector<float> obs(size_t(ObsDim(c)));
  DroneView view(c.env(), false), plain(c.env(), false);
  view.SetTeacher("rollout");
  plain.SetTeacher("belief");
  view.OnReset(r, 1, 0);
  plain.OnReset(r, 1, 0);
  int steps = 0, priced_steps = 0;
  for (; steps < 25 && !r.done; ++steps) {
    view.Observe(r, obs);
    plain.Observe(r, obs);
    EXPECT_TRUE(plain.teacher_costs().empty());
    const int move = view.teacher_move();
    ASSERT_GE(move, 0) << "step " << steps;
    const auto costs = view.teacher_costs();
    ASSERT_EQ(costs.size(), size_t(kNumActions)) << "step " << steps;
    EXPECT_EQ(costs[size_t(move)], 0.f) << "step " << steps;
    int priced = 0;
    for (int k = 0; k < kNumActions; ++k) {
      EXPECT_GE(costs[size_t(k)], 0.f) << "step " << steps << " move " << k;
      if (r.obstacle[size_t(k)]) {
        EXPECT_EQ(costs[size_t(k)], kInf) << "step " << steps;
      }
      priced += std::isfinite(costs[size_t(k)]) ? 1 : 0;
    }
    priced_steps += priced > 1 ? 1 : 0;
    world.Step(std::vector<int>{move});
    r = world.Final(0, 0);
    view.OnStep(r);
    plain.OnStep(r);
  }
  EXPECT_GE(steps, 10);
  EXPECT_GT(priced_steps, steps / 2);
}

// GIVEN soft labels in process, WHEN a rollout is collected and gathered THEN
// every labelled sample carries a distribution whose mode is the teacher's
// move; the loss with it differs from the hard one, and with one-hot targets
// it is the hard one bit for bit.
TEST(SoftTeacher, CollectionStoresTheDistributionAndTheLossUsesIt) {
  const proto::Config c = SoftConfig();
  const int B = c.topology().envs_per_world(), T = c.learner().rollout_steps();
  CollectedRollout collected(c, 4321);
  const Rollout& rollout = collected.rollout;
  const Learner& learner = collected.learner;
  std::vector<int32_t> order(size_t(rollout.sequences()));
  for (size_t i = 0; i < order.size(); ++i) order[i] = int32_t(i);
  nn::SequenceBatch batch;
  rollout.Gather(order, 0, int(order.size()), &batch);
  int labelled = 0, spread = 0;
  for (int i = 0; i < batch.rows(); ++i) {
    const int a = batch.teacher(i);
    if (batch.mask(i) == 0 || a < 0) continue;
    ++labelled;
    const auto p = batch.teacher_target.row(i);
    EXPECT_NEAR(p.sum(), 1.f, 1e-5) << i;
    EXPECT_EQ(p(a), p.maxCoeff()) << i;
    spread += p(a) < 0.99f ? 1 : 0;
  }
  ASSERT_EQ(labelled, T * B);
  EXPECT_GT(spread, 0);

  nn::PpoHyper soft = UpdateHyper(c, 0);
  ASSERT_TRUE(soft.soft_teacher_targets);
  nn::PpoHyper hard = soft;
  hard.soft_teacher_targets = false;
  nn::PpoWorkspace ws;
  std::vector<float> g_soft(size_t(learner.network().num_params())), g_hard(g_soft.size()),
      g_one_hot(g_soft.size());
  const nn::LossStats s = ComputePpoGradient(learner.network(), batch, soft, &ws, g_soft.data());
  const nn::LossStats h = ComputePpoGradient(learner.network(), batch, hard, &ws, g_hard.data());
  EXPECT_EQ(s.n_labelled, h.n_labelled);
  EXPECT_EQ(s.teacher_agreement, h.teacher_agreement);
  EXPECT_NE(s.imitation_loss, h.imitation_loss);
  batch.teacher_target.setZero();
  for (int i = 0; i < batch.rows(); ++i)
    if (batch.teacher(i) >= 0) batch.teacher_target(i, batch.teacher(i)) = 1.f;
  const nn::LossStats o = ComputePpoGradient(learner.network(), batch, soft, &ws, g_one_hot.data());
  EXPECT_EQ(o.imitation_loss, h.imitation_loss);
  EXPECT_EQ(0, std::memcmp(g_one_hot.data(), g_hard.data(), g_hard.size() * sizeof(float)));
}

// learner.imitation_temperature: >= 0, and > 0 only with the rollout teacher.
TEST(SoftTeacher, TemperatureIsValidated) {
  const auto refused = ExpectConfigRefused;
  const std::vector<std::string> on = {"env.coverage_inputs=true", "env.belief_inputs=true",
                                       "learner.imitation_coef=1",
                                       "learner.imitation_env_steps=1000"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> all = on;
    all.insert(all.end(), extra.begin(), extra.end());
    return all;
  };
  refused(with({"learner.imitation_teacher=rollout", "learner.imitation_temperature=-1"}),
          "learner.imitation_temperature = -1");
  refused(with({"learner.imitation_temperature=1"}),
          "needs learner.imitation_teacher: \"rollout\"");
  EXPECT_FALSE(UpdateHyper(LoadConfig("", with({"learner.imitation_teacher=rollout"})), 0)
                   .soft_teacher_targets);
}

}  // namespace
}  // namespace uavloc
