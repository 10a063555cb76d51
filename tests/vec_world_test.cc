// Vectorised worlds (world/vec_world.h): seeding, auto-reset, episode summaries.
#include "world/vec_world.h"

#include <gtest/gtest.h>

#include <random>

#include "common/map/map_io.h"
#include "world/scenario_source.h"

namespace uavloc {
namespace {

// Hands out a fixed list of scenarios in turn, per env; records the calls.
class ListSource : public ScenarioSource {
 public:
  explicit ListSource(std::vector<Scenario> list, std::vector<int>* calls)
      : list_(std::move(list)), calls_(calls) {}
  const Scenario& Next(int env_id, int drones, std::mt19937_64& rng) override {
    calls_->push_back(env_id);
    return list_[size_t(count_++) % list_.size()];
  }

 private:
  std::vector<Scenario> list_;
  std::vector<int>* calls_;
  int count_ = 0;
};

// 5x9 open room; the target is 3 cells east of drone 0's start, so one move E
// localizes it (d = 2, clear sight); drone 1 starts far in the NE corner.
Scenario Room(const std::string& layout) {
  Scenario s;
  s.name = layout;
  s.layout = layout;
  s.grid =
      ParseLayoutRows({".........", ".........", ".........", ".........", "........."}, "room");
  s.target = {2, 4};
  s.starts = {{2, 1}, {0, 8}};
  return s;
}

TEST(VecWorld, ResetsEveryEnvAndLaysActionsOutEnvMajor) {
  std::vector<int> calls;
  VecWorld vw(proto::EnvConfig{}, 3, 2, 11,
              std::make_unique<ListSource>(std::vector<Scenario>{Room("a")}, &calls));
  vw.ResetAll();
  EXPECT_EQ(calls, (std::vector<int>{0, 1, 2}));
  for (int e = 0; e < 3; ++e) {
    EXPECT_EQ(vw.Current(e, 0).position, (Cell{2, 1}));
    EXPECT_EQ(vw.Current(e, 0).episode, 0);
    EXPECT_EQ(vw.Final(e, 1).position, (Cell{0, 8}));
  }
  // WHEN env 1's drone 1 moves S and every other drone moves W
  std::vector<int> actions(6, 6);
  actions[1 * 2 + 1] = 4;
  vw.Step(actions);
  // THEN only that one went south
  EXPECT_EQ(vw.Current(1, 1).position, (Cell{1, 8}));
  EXPECT_EQ(vw.Current(0, 1).position, (Cell{0, 7}));
  EXPECT_EQ(vw.Current(2, 0).position, (Cell{2, 0}));
  EXPECT_TRUE(vw.finished().empty());
}

TEST(VecWorld, EnvRngIsSeedPlusEnvId) {
  // GIVEN noisy signal and seed 100: env e must match a World with rng(100 + e)
  proto::EnvConfig env;
  env.mutable_signal()->set_noise_std(0.2f);
  std::vector<int> calls;
  const Scenario room = Room("a");
  VecWorld vw(env, 3, 1, 100, std::make_unique<ListSource>(std::vector<Scenario>{room}, &calls));
  std::vector<std::mt19937_64> rngs;
  std::vector<World> worlds;
  for (int e = 0; e < 3; ++e) rngs.emplace_back(100 + e);
  for (int e = 0; e < 3; ++e) {
    worlds.emplace_back(env);
    worlds.back().SetRng(&rngs[size_t(e)]);
    worlds.back().Reset(room, 1, 0);
  }
  vw.ResetAll();
  // WHEN all step N twice THEN every env's noisy signal matches its twin
  for (int t = 0; t < 3; ++t) {
    for (int e = 0; e < 3; ++e) {
      EXPECT_EQ(vw.Current(e, 0).signal, worlds[size_t(e)].readings()[0].signal) << e << " " << t;
      EXPECT_EQ(vw.Current(e, 0).position, worlds[size_t(e)].readings()[0].position);
      worlds[size_t(e)].Step(std::vector<int>{0});
    }
    if (t < 2) vw.Step(std::vector<int>{0, 0, 0});
  }
  EXPECT_NE(vw.Current(0, 0).signal, vw.Current(1, 0).signal);
}

TEST(VecWorld, FinishedEpisodeIsSummarisedAndEnvReset) {
  std::vector<int> calls;
  VecWorld vw(
      proto::EnvConfig{}, 2, 1, 1,
      std::make_unique<ListSource>(std::vector<Scenario>{Room("first"), Room("second")}, &calls));
  vw.ResetAll();  // env 0 gets "first", env 1 "second"
  // WHEN env 0's drone moves E (d = 2 to the target: localized), env 1's moves W
  vw.Step(std::vector<int>{2, 6});
  // THEN env 0 finished with success; its Final reading shows it; Current is a new episode
  ASSERT_EQ(vw.finished().size(), 1u);
  const EpisodeSummary& s = vw.finished()[0];
  EXPECT_EQ(s.env, 0);
  EXPECT_EQ(s.episode, 0);
  EXPECT_TRUE(s.success);
  EXPECT_EQ(s.steps, 1);
  EXPECT_EQ(s.crashes, 0);
  EXPECT_EQ(s.layout, "first");
  EXPECT_TRUE(vw.Final(0, 0).done && vw.Final(0, 0).success && vw.Final(0, 0).localized);
  EXPECT_EQ(vw.Final(0, 0).position, (Cell{2, 2}));
  EXPECT_EQ(vw.Current(0, 0).episode, 1);
  EXPECT_EQ(vw.Current(0, 0).step, 0);
  EXPECT_EQ(vw.Current(0, 0).position, (Cell{2, 1}));
  EXPECT_EQ(vw.world(0).scenario().layout, "first");  // the list wrapped around
  EXPECT_FALSE(vw.Final(1, 0).done);
  EXPECT_EQ(calls, (std::vector<int>{0, 1, 0}));
  // WHEN env 1's drone flies off the map THEN a crash summary, and finished() holds only it
  vw.Step(std::vector<int>{4, 6});
  ASSERT_EQ(vw.finished().size(), 1u);
  EXPECT_EQ(vw.finished()[0].env, 1);
  EXPECT_FALSE(vw.finished()[0].success);
  EXPECT_EQ(vw.finished()[0].crashes, 1);
  EXPECT_EQ(vw.finished()[0].steps, 2);
  EXPECT_EQ(vw.finished()[0].layout, "second");
  EXPECT_TRUE(vw.Final(1, 0).crashed);
  EXPECT_TRUE(vw.Current(1, 0).active);
  EXPECT_EQ(calls, (std::vector<int>{0, 1, 0, 1}));
  vw.Step(std::vector<int>{4, 4});
  EXPECT_TRUE(vw.finished().empty());
}

TEST(VecWorld, TruncationEndsTheEpisode) {
  proto::EnvConfig env;
  env.set_max_steps(2);
  std::vector<int> calls;
  VecWorld vw(env, 1, 1, 1, std::make_unique<ListSource>(std::vector<Scenario>{Room("a")}, &calls));
  vw.ResetAll();
  vw.Step(std::vector<int>{4});
  EXPECT_TRUE(vw.finished().empty());
  vw.Step(std::vector<int>{4});
  ASSERT_EQ(vw.finished().size(), 1u);
  EXPECT_FALSE(vw.finished()[0].success);
  EXPECT_TRUE(vw.Final(0, 0).truncated);
  EXPECT_EQ(vw.Current(0, 0).episode, 1);
}

TEST(VecWorld, RejectsBadShapes) {
  std::vector<int> calls;
  EXPECT_THROW(VecWorld(proto::EnvConfig{}, 0, 1, 1,
                        std::make_unique<ListSource>(std::vector<Scenario>{Room("a")}, &calls)),
               std::invalid_argument);
  EXPECT_THROW(VecWorld(proto::EnvConfig{}, 1, 1, 1, nullptr), std::invalid_argument);
  VecWorld three(proto::EnvConfig{}, 1, 3, 1,
                 std::make_unique<ListSource>(std::vector<Scenario>{Room("a")}, &calls));
  EXPECT_THROW(three.ResetAll(), std::invalid_argument);  // the room has 2 starts
}

// GIVEN two VecWorlds with one seed on generated train maps, WHEN one takes
// Step() and the other StepEnv() for its envs in reverse order, then
// ResetDone(), THEN positions, episodes and summaries agree at every step:
// the halves in-process training runs in parallel give Step()'s results.
TEST(VecWorld, StepEnvInAnyOrderThenResetDoneEqualsStep) {
  proto::EnvConfig env;
  env.set_max_steps(12);  // episodes end, and envs reset, within the test
  env.set_train_max_rows(24), env.set_train_max_cols(32), env.set_train_layout_pool(4);
  VecWorld a(env, 5, 2, 21, MakeTrainSource(env, 21)), b(env, 5, 2, 21, MakeTrainSource(env, 21));
  a.ResetAll(), b.ResetAll();
  std::mt19937_64 rng(5);
  for (int t = 0; t < 40; ++t) {
    std::vector<int> actions(10);
    for (int& x : actions) x = int(rng() % 8);
    a.Step(actions);
    for (int e = 4; e >= 0; --e) b.StepEnv(e, actions);
    b.ResetDone();
    ASSERT_EQ(a.finished().size(), b.finished().size()) << "step " << t;
    for (size_t i = 0; i < a.finished().size(); ++i) {
      EXPECT_EQ(a.finished()[i].env, b.finished()[i].env) << "step " << t;
      EXPECT_EQ(a.finished()[i].steps, b.finished()[i].steps) << "step " << t;
    }
    for (int e = 0; e < 5; ++e)
      for (int d = 0; d < 2; ++d) {
        EXPECT_EQ(a.Current(e, d).position, b.Current(e, d).position) << "step " << t;
        EXPECT_EQ(a.Current(e, d).episode, b.Current(e, d).episode) << "step " << t;
        EXPECT_EQ(a.Final(e, d).done, b.Final(e, d).done) << "step " << t;
      }
  }
}

// GIVEN two worlds of one seed, on generated plans and on the authors' maps,
// WHEN one draws its next scenarios ahead after every step (as the DDS world
// does while its agents compute) THEN both run the same episodes — the same
// scenarios, positions and signals — and a scenario drawn ahead never
// overwrites the one the env is still flying. With signal noise (sensing
// draws from the env's rng) drawing ahead is refused.
TEST(VecWorld, ScenariosDrawnAheadEqualThoseDrawnAtTheReset) {
  for (const proto::MapSuite suite : {proto::TRAIN, proto::PAPER_TRAIN}) {
    proto::EnvConfig env;
    env.set_max_steps(9);
    env.set_train_suite(suite);
    env.set_train_max_rows(24), env.set_train_max_cols(32), env.set_train_layout_pool(4);
    env.set_paper_switch_every(1);
    VecWorld a(env, 4, 2, 7, MakeTrainSource(env, 7)), b(env, 4, 2, 7, MakeTrainSource(env, 7));
    a.ResetAll(), b.ResetAll();
    std::mt19937_64 rng(3);
    int resets = 0;
    for (int t = 0; t < 60; ++t) {
      ASSERT_TRUE(a.PrefetchResets());
      std::vector<int> actions(8);
      for (int& x : actions) x = int(rng() % 8);
      a.Step(actions), b.Step(actions);
      resets += int(b.finished().size());
      ASSERT_EQ(a.finished().size(), b.finished().size()) << "step " << t;
      for (int e = 0; e < 4; ++e) {
        const Scenario &sa = a.world(e).scenario(), &sb = b.world(e).scenario();
        EXPECT_EQ(sa.name, sb.name) << "step " << t;
        EXPECT_EQ(sa.target, sb.target) << "step " << t;
        EXPECT_EQ(sa.starts, sb.starts) << "step " << t;
        for (int d = 0; d < 2; ++d) {
          EXPECT_EQ(a.Current(e, d).position, b.Current(e, d).position) << "step " << t;
          EXPECT_EQ(a.Current(e, d).episode, b.Current(e, d).episode) << "step " << t;
          EXPECT_EQ(a.Current(e, d).signal, b.Current(e, d).signal) << "step " << t;
        }
      }
    }
    EXPECT_GE(resets, 20) << proto::MapSuite_Name(suite);  // the test saw many resets
  }
  proto::EnvConfig noisy;
  noisy.mutable_signal()->set_noise_std(0.1f);
  noisy.set_train_max_rows(24), noisy.set_train_max_cols(32), noisy.set_train_layout_pool(2);
  VecWorld n(noisy, 2, 1, 7, MakeTrainSource(noisy, 7));
  n.ResetAll();
  EXPECT_FALSE(n.PrefetchResets());
}

}  // namespace
}  // namespace uavloc
