// Network::PrepareRows and DroneSteps::PrepareAct: the recurrent product of a
// policy step computed ahead (the DDS agent does it while the next
// observation travels) changes no float of the step — the equivalence of the
// two runtimes (tests/integration/equivalence.sh) rests on it.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "agent/learned/drone_steps.h"
#include "common/nn/network.h"
#include "tests/drone_mask_harness.h"

namespace uavloc::nn {
namespace {

NetConfig SmallConfig(bool separate_critic) {
  return {.obs_dim = 17,
          .lstm_hidden = 24,
          .head_hidden = 16,
          .actions = 8,
          .recurrent = true,
          .separate_critic_lstm = separate_critic};
}

TEST(PreparedStep, EqualsTheStepWithoutItBitForBitIncludingRowsThatReset) {
  for (const bool separate : {false, true}) {
    // GIVEN a network, two equal 5-row states and random observations
    const NetConfig config = SmallConfig(separate);
    Network net(config);
    std::mt19937_64 rng(7);
    net.Init(&rng);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const int rows = 5, row0 = 1, batch = 3, steps = 12;
    RecurrentState plain, prepared;
    plain.Resize(config, rows), prepared.Resize(config, rows);
    plain.SetZero(), prepared.SetZero();
    StepWorkspace ws_plain, ws_prepared;
    MatX<float> l1, l2;
    VecX<float> v1, v2;
    std::vector<float> obs(size_t(batch) * config.obs_dim);
    for (int t = 0; t < steps; ++t) {
      for (float& x : obs) x = u(rng);
      // WHEN one steps rows [1, 4) as is, the other after PrepareRows, and
      // some rows start an episode in between (zeroed state and product)
      net.PrepareRows(row0, batch, prepared, &ws_prepared);
      std::vector<uint8_t> start(size_t(rows), 0);
      if (t % 4 == 3) start[size_t(row0 + t % batch)] = 1;
      plain.ResetRows(start), prepared.ResetRows(start);
      for (int r = 0; r < batch; ++r)
        if (start[size_t(row0 + r)]) {
          ws_prepared.recurrent.row(r).setZero();
          if (separate) ws_prepared.critic_recurrent.row(r).setZero();
        }
      net.StepRows(obs.data(), row0, batch, &plain, &l1, &v1, &ws_plain);
      net.StepRows(obs.data(), row0, batch, &prepared, &l2, &v2, &ws_prepared);
      // THEN logits, values and the states are equal bit for bit
      const std::string at =
          std::string(separate ? "separate critic" : "shared") + " t=" + std::to_string(t);
      EXPECT_TRUE(l1 == l2 && v1 == v2) << at;
      EXPECT_TRUE(plain.h == prepared.h && plain.c == prepared.c) << at;
      if (separate) {
        EXPECT_TRUE(plain.critic_h == prepared.critic_h && plain.critic_c == prepared.critic_c)
            << at;
      }
      // AND the product is used once: the next step without PrepareRows
      // computes its own
      EXPECT_FALSE(ws_prepared.recurrent_ready) << at;
    }
  }
}

TEST(PreparedStep, RejectsRowsOutsideTheState) {
  const NetConfig config = SmallConfig(false);
  Network net(config);
  RecurrentState state;
  state.Resize(config, 4);
  StepWorkspace ws;
  EXPECT_THROW(net.PrepareRows(2, 3, state, &ws), std::invalid_argument);
  EXPECT_FALSE(ws.recurrent_ready);
}

}  // namespace
}  // namespace uavloc::nn

namespace uavloc {
namespace {

// DroneSteps in two copies, one preparing each Act ahead (3 parallel parts of
// 7 rows), fed the same readings with episodes restarting on some rows: the
// same actions, log-probabilities, values and states.
TEST(PreparedStep, DroneStepsActAlikeWithAndWithoutPrepareAct) {
  testing::Swarm env(testing::Plan({".....", ".....", "....."}, {{1, 1}}), 1, DroneMask::kOff);
  const int obs_dim = 21;  // DESIGN's inputs with the neighbour flags (the harness's view)
  const nn::NetConfig config = {
      .obs_dim = obs_dim, .lstm_hidden = 24, .head_hidden = 16, .actions = 8, .recurrent = true};
  nn::Network net(config);
  std::mt19937_64 init(3);
  net.Init(&init);
  proto::LearnerConfig learner;
  learner.set_parallel_parts(3);
  const int rows = 7, steps = 10;
  DroneSteps plain(learner, rows, obs_dim), prepared(learner, rows, obs_dim);
  plain.ResetState(config), prepared.ResetState(config);
  Rollout r1(steps, rows, steps, obs_dim, config), r2(steps, rows, steps, obs_dim, config);
  std::mt19937_64 rng1(11), rng2(11);
  const SensorReading& f = env.world.readings()[0];
  for (int t = 0; t < steps; ++t) {
    for (DroneSteps* d : {&plain, &prepared})
      for (int r = 0; r < rows; ++r)
        (t == 0 || (t + r) % 4 == 0) ? d->Start(r, env.views[0], f)
                                     : d->Continue(r, env.views[0], f);
    plain.Act(net, &rng1, &r1, t);
    prepared.Act(net, &rng2, &r2, t);
    EXPECT_EQ(plain.actions(), prepared.actions()) << "t=" << t;
    prepared.PrepareAct(net);  // the next Act uses it
  }
  EXPECT_TRUE(plain.state().h == prepared.state().h && plain.state().c == prepared.state().c);
  for (int t = 0; t < steps; ++t)
    for (int r = 0; r < rows; ++r) {
      EXPECT_EQ(r1.action(t)[r], r2.action(t)[r]);
      EXPECT_EQ(r1.logp(t)[r], r2.logp(t)[r]);
      EXPECT_EQ(r1.value(t)[r], r2.value(t)[r]);
    }
  // AND the rows differ from each other (the test is not of identical rows)
  EXPECT_FALSE(plain.state().h.row(0) == plain.state().h.row(1));
}

}  // namespace
}  // namespace uavloc
