// The `bayes` searcher: its posterior (agent/search/target_posterior.h) against
// SignalBelief on the ideal model, under the radio model, with a moving target
// and several targets, and whole episodes of the policy.
#include "agent/search/target_posterior.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "agent/search/baselines.h"
#include "common/map/map_io.h"
#include "common/sensing/radio.h"
#include "common/sensing/signal.h"
#include "trainer/evaluate.h"

namespace uavloc {
namespace {

// A reading at p on an open rows x cols map, with signal s.
SensorReading At(Cell p, float s, int rows, int cols) {
  SensorReading r;
  r.position = p;
  r.signal = s;
  r.map_rows = rows;
  r.map_cols = cols;
  for (int a = 0; a < kNumActions; ++a) {
    const Cell c = Moved(p, a);
    r.obstacle[a] = c.row < 0 || c.row >= rows || c.col < 0 || c.col >= cols;
  }
  return r;
}

double Sum(const TargetPosterior& post) {
  double sum = 0;
  for (int i = 0; i < post.rows() * post.cols(); ++i) sum += post.P(i);
  return sum;
}

// GIVEN the ideal signal (exact, quantised, noisy) WHEN SignalBelief and the
// posterior take the same readings THEN the most probable cells are exactly
// the belief's candidates after every reading.
TEST(TargetPosterior, IdealTopSetEqualsBeliefCandidates) {
  constexpr int kSide = 21;
  const Cell target{12, 14};
  const std::vector<Cell> path = {{2, 2}, {10, 10}, {13, 10}, {12, 11}, {0, 20}};
  for (int mode = 0; mode < 3; ++mode) {
    proto::EnvConfig env;
    if (mode == 1) env.mutable_signal()->set_quantize(true);
    if (mode == 2) env.mutable_signal()->set_noise_std(0.05f);
    SignalBelief belief;
    belief.Reset(kSide, kSide, 10, env);
    TargetPosterior post;
    post.Reset(kSide, kSide, env);
    for (size_t k = 0; k < path.size(); ++k) {
      const double d = Distance(path[k], target);
      float s = env.signal().quantize() ? QuantizedStrength(SignalSection(d, env.signal()))
                                        : SignalStrength(d, env.signal());
      if (mode == 2 && k == 2) s += 0.3f;  // a reading far off: contradictions
      const SensorReading r = At(path[k], s, kSide, kSide);
      belief.Add(r);
      post.Add(r);
      EXPECT_EQ(post.TopCount(), belief.Candidates()) << "mode " << mode << " reading " << k;
      for (int i = 0; i < kSide * kSide; ++i) {
        ASSERT_EQ(post.IsTop(i), belief.IsCandidate(i))
            << "mode " << mode << " reading " << k << " cell " << i;
        ASSERT_EQ(post.Level(i), belief.Key(i)) << "mode " << mode << " cell " << i;
      }
    }
    EXPECT_NEAR(Sum(post), 1.0, 1e-9);
  }
}

proto::EnvConfig RadioEnv() {
  proto::EnvConfig env;
  env.mutable_radio()->set_enabled(true);
  env.set_max_steps(600);
  return env;
}

// A radio reading at p of a target at t on grid g (shadowing of seed 7).
SensorReading RadioAt(const Grid& g, Cell p, Cell t, const proto::EnvConfig& env) {
  const RadioModel radio(env.radio());
  return At(p, radio.Normalise(radio.ReportedRssi(g, p, t, 7, nullptr)), g.rows(), g.cols());
}

// GIVEN heard radio readings around a target on an open map WHEN the
// posterior takes them THEN without shadowing the true cell is more probable
// than every cell 8 or more away from it; with the default shadowing (4 dB,
// unknowable per cell) the disc of 6 cells around the truth holds over 4
// times its prior share of the mass.
TEST(TargetPosterior, RadioReadingsFavourTheTrueCell) {
  const Grid g(40, 40);
  const Cell target{20, 20};
  for (float shadowing : {0.f, 4.f}) {
    proto::EnvConfig env = RadioEnv();
    env.mutable_radio()->set_shadowing_std_db(shadowing);
    TargetPosterior post;
    post.Reset(40, 40, env);
    for (Cell p : {Cell{14, 14}, Cell{14, 26}, Cell{27, 20}, Cell{20, 10}, Cell{20, 31}}) {
      const SensorReading r = RadioAt(g, p, target, env);
      ASSERT_GT(r.signal, 0.f) << "heard";
      post.Add(r);
    }
    EXPECT_TRUE(post.HasRing());
    EXPECT_NEAR(Sum(post), 1.0, 1e-9);
    const double truth = post.P(g.Index(target));
    EXPECT_GT(truth, 5.0 / (40 * 40)) << "shadowing " << shadowing;
    double near = 0, prior = 0;
    for (int i = 0; i < g.size(); ++i) {
      const double d = Distance(g.CellAt(i), target);
      near += d <= 6 ? post.P(i) : 0.0;
      prior += d <= 6 ? 1.0 / g.size() : 0.0;
      if (shadowing == 0 && d >= 8) {
        EXPECT_GT(truth, post.P(i)) << "cell " << i;
      }
    }
    EXPECT_GT(near, 4 * prior) << "shadowing " << shadowing;
  }
}

// GIVEN a moving target whose posterior sits on 4 cells WHEN one motion step
// runs THEN the mass stays 1, the 4 cells keep (1 - v) of theirs plus inflow,
// and their neighbours, nearly empty before, gain v / 8 of a cell's mass.
TEST(TargetPosterior, DiffusionKeepsTheMassAndSpreads) {
  proto::EnvConfig env;
  env.set_target_speed(0.5f);
  TargetPosterior post;
  post.Reset(9, 9, env);
  // s for d = 2 from the centre: the ring is (2, 4), (6, 4), (4, 2), (4, 6).
  post.Add(At({4, 4}, SignalStrength(2.0, env.signal()), 9, 9));
  const int ring = 2 * 9 + 4, neighbour = 1 * 9 + 4;
  ASSERT_EQ(post.TopCount(), 4);
  ASSERT_NEAR(post.P(ring), 0.25, 1e-6);
  ASSERT_LT(post.P(neighbour), 1e-6);
  post.Predict();
  EXPECT_NEAR(Sum(post), 1.0, 1e-12);
  EXPECT_NEAR(post.P(ring), 0.5 * 0.25, 1e-6);  // no ring cell neighbours another
  EXPECT_NEAR(post.P(neighbour), 0.5 * 0.25 / 8, 1e-6);
  EXPECT_EQ(post.TopCount(), 4);  // still the most probable
}

// GIVEN two targets (readings are the strongest unfound one) WHEN a reading
// says "at distance 4" THEN a cell predicting a weaker signal (distance 5 or
// 20) stays among the most probable, one predicting a stronger signal
// (distance 2) does not; with one target the distance-5 cell is ruled out.
TEST(TargetPosterior, SeveralTargetsBoundOnlyFromAbove) {
  const Cell p{15, 15};
  const int weaker = (15 + 5) * 40 + 15, far = (15 + 20) * 40 + 15, stronger = (15 + 2) * 40 + 15;
  for (bool radio : {false, true}) {
    proto::EnvConfig env = radio ? RadioEnv() : proto::EnvConfig{};
    env.mutable_radio()->set_shadowing_std_db(0);  // a reading exactly as predicted
    env.set_targets(2);
    const Grid g(40, 40);
    const SensorReading r =
        radio ? RadioAt(g, p, {19, 15}, env) : At(p, SignalStrength(4.0, env.signal()), 40, 40);
    TargetPosterior post;
    post.Reset(40, 40, env);
    post.Add(r);
    EXPECT_FALSE(post.HasRing()) << "radio " << radio;
    EXPECT_TRUE(post.IsTop(weaker)) << "radio " << radio;
    EXPECT_TRUE(post.IsTop(far)) << "radio " << radio;
    EXPECT_LT(post.P(stronger), 0.1 * post.P(weaker)) << "radio " << radio;
    env.set_targets(1);
    TargetPosterior single;
    single.Reset(40, 40, env);
    single.Add(r);
    const int band = (15 + 4) * 40 + 15;
    EXPECT_LT(single.P(far), 0.1 * single.P(band)) << "radio " << radio;
  }
}

Scenario Rooms() {
  Scenario s;
  s.name = s.layout = "rooms";
  s.grid = ParseLayoutRows(
      {"#########################", "#.......#.......#.......#", "#.......#.......#.......#",
       "#.......#...............#", "#...............#.......#", "#.......#.......#.......#",
       "#####.#######.#####.#####", "#.......#.......#.......#", "#.......#...............#",
       "#.......#.......#.......#", "#...............#.......#", "#########################"},
      "rooms");
  s.target = {9, 21};
  s.starts = {{2, 2}, {1, 1}};
  return s;
}

// GIVEN the radio model on a map of rooms WHEN `bayes` flies with 1 and 2
// drones THEN it finds the target without a crash.
TEST(BayesPolicy, FindsTheTargetWithTheRadioModel) {
  const std::vector<Scenario> maps = {Rooms()};
  for (int drones : {1, 2}) {
    auto policy = MakeBaselinePolicy("bayes", RadioEnv(), 5);
    ASSERT_NE(policy, nullptr);
    const EvalReport rep = Evaluate(*policy, maps, drones, RadioEnv());
    ASSERT_EQ(rep.episodes.size(), 1u);
    EXPECT_TRUE(rep.episodes[0].success) << drones << " drones";
    EXPECT_EQ(rep.episodes[0].crashes, 0) << drones << " drones";
  }
}

// GIVEN two targets in different rooms WHEN `bayes` flies one drone, with the
// ideal signal and with the radio model THEN it finds both without a crash.
TEST(BayesPolicy, FindsEveryTargetOfSeveral) {
  Scenario s = Rooms();
  s.extra_targets = {{4, 12}};
  const std::vector<Scenario> maps = {s};
  for (bool radio : {false, true}) {
    proto::EnvConfig env = RadioEnv();
    env.mutable_radio()->set_enabled(radio);
    env.set_targets(2);
    auto policy = MakeBaselinePolicy("bayes", env, 5);
    const EvalReport rep = Evaluate(*policy, maps, 1, env);
    ASSERT_EQ(rep.episodes.size(), 1u);
    EXPECT_TRUE(rep.episodes[0].success) << "radio " << radio;
    EXPECT_EQ(rep.episodes[0].crashes, 0) << "radio " << radio;
  }
}

// GIVEN the same seed WHEN `bayes` runs twice with a moving target THEN every
// drone flies the same path.
TEST(BayesPolicy, SameSeedSameActions) {
  proto::EnvConfig env = RadioEnv();
  env.set_target_speed(0.3f);
  const std::vector<Scenario> maps = {Rooms()};
  EvalReport reps[2];
  for (EvalReport& rep : reps) {
    auto policy = MakeBaselinePolicy("bayes", env, 11);
    rep = Evaluate(*policy, maps, 2, env, /*record_paths=*/true);
  }
  ASSERT_EQ(reps[0].episodes.size(), 1u);
  EXPECT_GT(reps[0].episodes[0].steps, 0);
  EXPECT_EQ(reps[0].episodes[0].steps, reps[1].episodes[0].steps);
  EXPECT_EQ(reps[0].episodes[0].paths, reps[1].episodes[0].paths);
}

}  // namespace
}  // namespace uavloc
