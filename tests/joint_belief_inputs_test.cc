// env.joint_belief_inputs: the solo and the joint searcher's moves side by
// side in one observation (agent/view/drone_view.h), and the widening of a policy
// trained without them (learner.init_policy, nn::CopyWidened).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <span>
#include <stdexcept>
#include <vector>

#include "agent/learned/delta_exchange.h"
#include "agent/view/drone_view.h"
#include "common/config.h"
#include "common/nn/network.h"
#include "tests/drone_view_fixtures.h"
#include "trainer/learner.h"
#include "world/world.h"

namespace uavloc {
namespace {

// One swarm of views under one env, its deltas exchanged as a run would.
struct Views {
  proto::EnvConfig env;
  std::vector<DroneView> views;
  DeltaExchange exchange;
  std::mt19937_64 rng{1};
  std::vector<std::vector<float>> obs;
  Views(const proto::EnvConfig& e, const World& w, int n)
      : env(e), views(size_t(n), DroneView(e, true)), exchange(e, n) {
    for (int d = 0; d < n; ++d) views[size_t(d)].OnReset(w.readings()[size_t(d)], n, d);
    exchange.Exchange(0, views, rng);
    obs.assign(size_t(n), std::vector<float>(size_t(views[0].obs_dim())));
  }
  void Step(const World& w) {
    for (size_t d = 0; d < views.size(); ++d) views[d].OnStep(w.readings()[d]);
    exchange.Exchange(w.step(), views, rng);
  }
  void Observe(const World& w) {
    for (size_t d = 0; d < views.size(); ++d) views[d].Observe(w.readings()[d], obs[d]);
  }
};

std::span<const float> Cols(const std::vector<float>& v, size_t from, size_t n) {
  return std::span(v).subspan(from, n);
}

// A swarm flying by its joint columns: at every step the solo columns are
// what a view with solo plans only shows, the joint columns what a view with
// env.input_searcher_joint shows in its belief columns, and the quadrant
// flags sit after them.
TEST(JointBeliefInputs, SitBesideTheSoloOnes) {
  Scenario s = TwoRooms();
  s.starts = {{1, 1}, {1, 3}, {3, 1}};
  const int n = 3;
  proto::EnvConfig solo_env = BeliefInputsEnv();
  solo_env.set_share_readings(true);
  proto::EnvConfig joint_env = solo_env, both_env = solo_env;
  joint_env.set_input_searcher_joint(true);
  both_env.set_joint_belief_inputs(true);
  World w(both_env);
  w.Reset(s, n, 0);
  Views solo(solo_env, w, n), joint(joint_env, w, n), both(both_env, w, n);
  ASSERT_EQ(both.views[0].obs_dim(), 45);
  int parted = 0;
  for (bool start = true; !w.done(); start = false) {
    if (!start) {
      solo.Step(w), joint.Step(w), both.Step(w);
    }
    solo.Observe(w), joint.Observe(w), both.Observe(w);
    std::vector<int> moves(size_t(n), 0);
    for (size_t d = 0; d < size_t(n); ++d) {
      const std::vector<float>& b = both.obs[d];
      ASSERT_TRUE(std::ranges::equal(Cols(b, 0, 33), Cols(solo.obs[d], 0, 33)))
          << "step " << w.step();
      ASSERT_TRUE(std::ranges::equal(Cols(b, 33, 8), Cols(joint.obs[d], 25, 8)))
          << "step " << w.step();
      ASSERT_TRUE(std::ranges::equal(Cols(b, 41, 4), Cols(solo.obs[d], 33, 4)))
          << "step " << w.step();
      const auto j = Cols(b, 33, 8);
      moves[d] = int(std::find(j.begin(), j.end(), 1.f) - j.begin()) % kNumActions;
      parted += !std::ranges::equal(Cols(b, 25, 8), j);
    }
    w.Step(moves);
  }
  EXPECT_TRUE(w.success());
  EXPECT_GT(parted, 0) << "the solo and the joint plan should part somewhere";
}

// A lone drone's joint plan is its solo plan.
TEST(JointBeliefInputs, AloneTheJointMoveIsTheSoloMove) {
  proto::EnvConfig env = BeliefInputsEnv();
  env.set_joint_belief_inputs(true);
  const Scenario s = TwoRooms();  // outlives the episode (World::Reset)
  World w(env);
  w.Reset(s, 1, 0);
  Views v(env, w, 1);
  for (bool start = true; !w.done(); start = false) {
    if (!start) v.Step(w);
    v.Observe(w);
    ASSERT_TRUE(std::ranges::equal(Cols(v.obs[0], 25, 8), Cols(v.obs[0], 33, 8)));
    const auto j = Cols(v.obs[0], 33, 8);
    const int m = int(std::find(j.begin(), j.end(), 1.f) - j.begin()) % kNumActions;
    w.Step(std::vector<int>{m});
  }
  EXPECT_TRUE(w.success());
}

TEST(JointBeliefInputs, NeedBeliefInputsAndSoloPlans) {
  proto::EnvConfig env;
  env.set_coverage_inputs(true);
  env.set_joint_belief_inputs(true);
  EXPECT_THROW(DroneView(env, true), std::invalid_argument);
  // Nor with the solo inputs turned joint: the two groups would be one plan
  // twice (a 45-input policy evaluated under a joint-plan config).
  env.set_belief_inputs(true);
  env.set_input_searcher_joint(true);
  EXPECT_THROW(DroneView(env, InputGroups{true, true, true, true}), std::invalid_argument);
}

// Observation columns of fewer groups inside more: the joint group lands
// between the belief inputs and the quadrant flags; a group `to` lacks is refused.
TEST(JointBeliefInputs, InputColumnsIn) {
  const InputGroups from{true, true, true}, to{true, true, true, true};
  const std::vector<int> cols = InputColumnsIn(from, to);
  ASSERT_EQ(cols.size(), 37u);
  for (int i = 0; i < 33; ++i) EXPECT_EQ(cols[size_t(i)], i);
  for (int i = 33; i < 37; ++i) EXPECT_EQ(cols[size_t(i)], i + 8);
  const std::vector<int> same = InputColumnsIn(to, to);
  for (int i = 0; i < 45; ++i) EXPECT_EQ(same[size_t(i)], i);
  EXPECT_THROW(InputColumnsIn(to, from), std::invalid_argument);
  try {
    InputColumnsIn(InputGroups{.neighbour = true}, InputGroups{});
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "a policy with the neighbour inputs cannot be read by an observation "
                 "without them");
  }
}

// The widened network computes what the old one did, whatever the new
// columns hold: their weights start at zero.
TEST(JointBeliefInputs, WidenedNetworkActsAsBefore) {
  for (const bool recurrent : {true, false}) {
    nn::NetConfig a;
    a.obs_dim = 37, a.lstm_hidden = 16, a.head_hidden = 8, a.recurrent = recurrent;
    nn::NetConfig b = a;
    b.obs_dim = 45;
    nn::Network from(a), to(b);
    std::mt19937_64 rng(3);
    from.Init(&rng);
    to.Init(&rng);
    const std::vector<int> cols = InputColumnsIn(InputGroupsOfWidth(37), InputGroupsOfWidth(45));
    nn::CopyWidened(from, cols, &to);
    const int batch = 4;
    nn::MatX<float> x(batch, 37), y(batch, 45);
    std::normal_distribution<float> noise;
    for (int r = 0; r < batch; ++r) {
      for (int c = 0; c < 45; ++c) y(r, c) = noise(rng);  // new columns: anything
      for (int c = 0; c < 37; ++c) x(r, c) = y(r, cols[size_t(c)]);
    }
    nn::RecurrentState sa, sb;
    sa.Resize(a, batch), sb.Resize(b, batch);
    nn::MatX<float> la, lb;
    nn::VecX<float> va, vb;
    for (int t = 0; t < 3; ++t) {
      from.Step(x, &sa, &la, &va);
      to.Step(y, &sb, &lb, &vb);
      EXPECT_TRUE(la.isApprox(lb, 1e-5f)) << "recurrent " << recurrent << " step " << t;
      EXPECT_TRUE(va.isApprox(vb, 1e-5f)) << "recurrent " << recurrent << " step " << t;
    }
  }
  nn::NetConfig small, other;
  small.obs_dim = 37, small.lstm_hidden = 16, small.head_hidden = 8;
  other = small;
  other.obs_dim = 45, other.lstm_hidden = 32;
  nn::Network from(small), to(other);
  EXPECT_THROW(
      nn::CopyWidened(from, InputColumnsIn(InputGroupsOfWidth(37), InputGroupsOfWidth(45)), &to),
      std::invalid_argument);
}

// learner.init_policy: a 37-input policy starts a 45-input run acting as it
// did; a 45-input policy cannot start a run without the joint inputs.
TEST(JointBeliefInputs, InitPolicyIsWidenedNotNarrowed) {
  const std::vector<std::string> swarm = {"topology.drones_per_world=2", "env.coverage_inputs=true",
                                          "env.belief_inputs=true", "learner.lstm_hidden=16",
                                          "learner.head_hidden=8"};
  const proto::Config narrow = LoadConfig("", swarm);
  ASSERT_EQ(ObsDim(narrow), 37);
  Learner from(narrow, 37);
  const std::string path = ::testing::TempDir() + "narrow_policy.pb";
  from.SavePolicy(path, 0);
  std::vector<std::string> wide_set = swarm;
  wide_set.push_back("env.joint_belief_inputs=true");
  wide_set.push_back("learner.init_policy=" + path);
  const proto::Config wide = LoadConfig("", wide_set);
  ASSERT_EQ(ObsDim(wide), 45);
  Learner to(wide, 45);
  nn::MatX<float> x = nn::MatX<float>::Random(3, 37), y = nn::MatX<float>::Random(3, 45);
  const std::vector<int> cols = InputColumnsIn(InputGroupsOf(narrow), InputGroupsOf(wide));
  for (int c = 0; c < 37; ++c) y.col(cols[size_t(c)]) = x.col(c);
  nn::RecurrentState sa, sb;
  sa.Resize(from.network().config(), 3), sb.Resize(to.network().config(), 3);
  nn::MatX<float> la, lb;
  nn::VecX<float> va, vb;
  from.network().Step(x, &sa, &la, &va);
  to.network().Step(y, &sb, &lb, &vb);
  EXPECT_TRUE(la.isApprox(lb, 1e-5f));
  EXPECT_TRUE(va.isApprox(vb, 1e-5f));

  const std::string wide_path = ::testing::TempDir() + "wide_policy.pb";
  to.SavePolicy(wide_path, 0);
  std::vector<std::string> back = swarm;
  back.push_back("learner.init_policy=" + wide_path);
  try {
    Learner l(LoadConfig("", back), 37);
    ADD_FAILURE() << "a 45-input policy started a 37-input run";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("learner.init_policy " + wide_path +
                                         ": a policy with the joint belief inputs cannot be read"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace uavloc
