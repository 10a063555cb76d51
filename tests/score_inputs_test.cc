// env.score_inputs: per move, how the `belief` searcher's goals through that
// move compare with its choice, and where the candidates lie
// (agent/search/move_scores.h), after the belief and joint inputs.
#include <gtest/gtest.h>

#include <numeric>
#include <stdexcept>
#include <vector>

#include "agent/search/move_scores.h"
#include "agent/view/drone_view.h"
#include "common/config.h"
#include "tests/drone_view_fixtures.h"
#include "tests/teacher_fixtures.h"
#include "world/world.h"

namespace uavloc {
namespace {

proto::EnvConfig ScoreEnv() {
  proto::EnvConfig env = BeliefInputsEnv();
  env.set_score_inputs(true);
  return env;
}

// GIVEN a drone flying `belief` in the two rooms, WHEN it observes at every
// step THEN the score inputs sit after the belief inputs (before the
// quadrant flags), the searcher's own direction scores 1 while it sweeps,
// every score is in [0, 1], the shares of the candidates sum to 1, moves
// into a sensed wall score 0, and the other columns are those of a view
// without the scores.
TEST(ScoreInputs, RankTheSearchersMovesAndShareTheCandidates) {
  const Scenario s = TwoRooms();
  const proto::EnvConfig env = ScoreEnv();
  World w(env);
  w.Reset(s, 1, 0);
  DroneView with(env, true), without(BeliefInputsEnv(), true);
  ASSERT_EQ(with.obs_dim(), 53);
  ASSERT_EQ(without.obs_dim(), 37);
  with.OnReset(w.readings()[0], 1, 0);
  without.OnReset(w.readings()[0], 1, 0);
  std::vector<float> a(53), b(37);
  const int belief_at = BeliefObsOffset(InputGroups{true, true, true, false, true});
  const int scores_at = belief_at + kBeliefObsDim;
  int sweeping_steps = 0;
  bool heard = false;
  for (int step = 0; step < 40 && !w.readings()[0].done; ++step) {
    const SensorReading& r = w.readings()[0];
    with.Observe(r, a);
    without.Observe(r, b);
    for (int i = 0; i < scores_at; ++i) ASSERT_EQ(a[size_t(i)], b[size_t(i)]) << step << " " << i;
    for (int q = 0; q < 4; ++q) ASSERT_EQ(a[size_t(49 + q)], b[size_t(33 + q)]) << step;
    const int move = int(std::max_element(b.begin() + belief_at, b.begin() + belief_at + 8) -
                         (b.begin() + belief_at));
    double share = 0;
    for (int k = 0; k < kNumActions; ++k) {
      const float score = a[size_t(scores_at + k)], part = a[size_t(scores_at + 8 + k)];
      EXPECT_GE(score, 0.f);
      EXPECT_LE(score, 1.f);
      EXPECT_GE(part, 0.f);
      if (FlagsCrash(r, k)) {
        EXPECT_EQ(score, 0.f) << step << " move " << k;
      }
      share += part;
    }
    EXPECT_NEAR(share, 1.0, 1e-5) << step;
    heard |= r.signal > 0;
    if (!heard) {  // sweeping: the searcher's goal is the best score
      EXPECT_EQ(a[size_t(scores_at + move)], 1.f) << step;
      ++sweeping_steps;
    }
    std::vector<int> actions = {move};
    w.Step(actions);
    with.OnStep(w.readings()[0]);
    without.OnStep(w.readings()[0]);
  }
  EXPECT_GT(sweeping_steps, 3);
}

// Widths with the scores map back to their groups; a 37-input policy widened
// to 53 keeps its columns, the quadrant flags moving past the 16 scores; the
// config refuses the scores without belief inputs, with the joint searcher
// input or with the `bayes` searcher, naming the field.
TEST(ScoreInputs, WidthsWideningAndConfig) {
  EXPECT_EQ(InputGroupsOfWidth(49), (InputGroups{false, true, true, false, true}));
  EXPECT_EQ(InputGroupsOfWidth(53), (InputGroups{true, true, true, false, true}));
  EXPECT_EQ(InputGroupsOfWidth(57), (InputGroups{false, true, true, true, true}));
  EXPECT_EQ(InputGroupsOfWidth(61), (InputGroups{true, true, true, true, true}));
  const std::vector<int> cols =
      InputColumnsIn(InputGroupsOfWidth(37), InputGroupsOfWidth(53));
  ASSERT_EQ(cols.size(), 37u);
  for (int i = 0; i < 33; ++i) EXPECT_EQ(cols[size_t(i)], i);
  for (int i = 33; i < 37; ++i) EXPECT_EQ(cols[size_t(i)], i + 16);
  EXPECT_THROW(InputColumnsIn(InputGroupsOfWidth(53), InputGroupsOfWidth(45)),
               std::invalid_argument);
  const auto refused = ExpectConfigRefused;
  refused({"env.coverage_inputs=true", "env.score_inputs=true"}, "score_inputs");
  refused({"env.coverage_inputs=true", "env.belief_inputs=true", "env.score_inputs=true",
           "env.input_searcher_joint=true"},
          "env.score_inputs excludes env.input_searcher_joint");
  refused({"env.coverage_inputs=true", "env.belief_inputs=true", "env.score_inputs=true",
           "env.input_searcher=bayes"},
          "env.score_inputs needs env.input_searcher \"belief\"");
  EXPECT_NO_THROW(LoadConfig("", {"env.coverage_inputs=true", "env.belief_inputs=true",
                                  "env.score_inputs=true"}));
}

}  // namespace
}  // namespace uavloc
