// A privileged imitation teacher (learner.imitation_teacher with
// env.rollout.diagnostic_true_walls): the `rollout` searcher planning in the
// true building labels the states, while the student's inputs stay what the
// drone senses. Checked: the view hands the walls to the teacher only, the
// in-process collection labels with it, and a DDS agent refuses it.
#include <gtest/gtest.h>

#include "agent/learned/drone_agent.h"
#include "agent/learned/swarm_collector.h"
#include "agent/view/drone_view.h"
#include "common/config.h"
#include "common/thread_pool.h"
#include "tests/teacher_fixtures.h"
#include "trainer/learner.h"
#include "world/vec_world.h"

namespace uavloc {
namespace {

proto::Config TeacherConfig() {
  proto::Config c = SmallTeacherConfig();
  auto* r = c.mutable_env()->mutable_rollout();
  r->set_diagnostic_true_walls(true);
  ValidateConfig(c, "TeacherConfig");
  return c;
}

// GIVEN a view whose teacher plans in the true building, WHEN it observes
// THEN without the building it refuses, naming the option; with it, along an
// episode flown by the teacher, each label is the rollout's move given that
// building as ground truth, and the inputs are those of a view without it.
TEST(PrivilegedTeacher, ViewGivesTheTrueBuildingToTheTeacherOnly) {
  const proto::Config c = TeacherConfig();
  ASSERT_TRUE(PrivilegedTeacher(c));
  VecWorld world(c.env(), 1, 1, 77, MakeTrainSource(c.env(), 77));
  world.ResetAll();
  const SensorReading& first = world.Current(0, 0);
  const Scenario& truth = world.world(0).scenario();
  std::vector<float> obs(size_t(ObsDim(c))), plain_obs(obs.size());

  DroneView blind(c.env(), false);
  blind.SetTeacher("rollout");
  blind.OnReset(first, 1, 0);
  try {
    blind.Observe(first, obs);
    FAIL() << "the true-walls teacher labelled without the building";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("env.rollout.diagnostic_true_walls"), std::string::npos)
        << e.what();
  }

  // Fly the teacher's moves: at every step the label is the move of a
  // rollout of its own, given the same replica, reading and true building,
  // and the inputs stay those of a view that has no building.
  DroneView taught(c.env(), false), plain(c.env(), false);
  taught.SetTeacher("rollout");
  taught.OnReset(first, 1, 0);
  taught.SetTeacherBuilding(truth.grid);
  plain.OnReset(first, 1, 0);
  auto rollout = MakeBaselinePolicy("rollout", c.env(), c.env().rollout().seed());
  SensorReading r = first;
  int steps = 0;
  for (; steps < 25 && !r.done; ++steps) {
    taught.Observe(r, obs);
    plain.Observe(r, plain_obs);
    ASSERT_EQ(obs, plain_obs) << "step " << steps;
    DroneContext ctx;
    ctx.reading = &r;
    ctx.replica = &taught.replica();
    ctx.episode_start = steps == 0;
    ctx.privileged = &truth;
    int move = -1;
    rollout->Act(1, 1, std::span(&ctx, 1), std::span(&move, 1));
    ASSERT_GE(taught.teacher_move(), 0) << "step " << steps;
    ASSERT_EQ(taught.teacher_move(), move) << "step " << steps;
    world.Step(std::vector<int>{move});
    r = world.Final(0, 0);
    taught.OnStep(r);
    plain.OnStep(r);
  }
  EXPECT_GE(steps, 10);
}

// GIVEN the privileged teacher in process, WHEN a rollout is collected THEN
// every step of every env has the teacher's label (the collector hands each
// episode's building to the views; without it the teacher would refuse).
TEST(PrivilegedTeacher, InProcessCollectionLabelsEveryStep) {
  const proto::Config c = TeacherConfig();
  const int B = c.topology().envs_per_world(), T = c.learner().rollout_steps();
  const CollectedRollout collected(c, 4321);
  const Rollout& rollout = collected.rollout;
  int labelled = 0;
  for (int t = 0; t < T; ++t)
    for (int r = 0; r < B; ++r) labelled += rollout.teacher(t, r) >= 0;
  EXPECT_EQ(labelled, T * B);
}

// GIVEN the privileged teacher, WHEN a DDS agent is made to train with it THEN
// it refuses, naming the option and what is allowed: an agent has no ground
// truth. Evaluating with that config is fine (the teacher only trains).
TEST(PrivilegedTeacher, DdsAgentRefusesIt) {
  const proto::Config c = TeacherConfig();
  try {
    DroneAgent agent(c, 0, 0, 1, 3, AgentMode::kTrain, c.seed(), 1);
    FAIL() << "a DDS agent accepted the true-walls teacher";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("env.rollout.diagnostic_true_walls"), std::string::npos) << what;
    EXPECT_NE(what.find("allowed"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(DroneAgent(c, 0, 0, 1, 3, AgentMode::kExecute, c.seed(), 1));
}

}  // namespace
}  // namespace uavloc
