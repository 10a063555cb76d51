// Evaluation metrics (trainer/evaluate.h) against hand-computed values, the
// evaluation loop with scripted policies, MapDelta delivery, and the report.
#include "trainer/evaluate.h"

#include <gtest/gtest.h>

#include <functional>

#include "common/map/map_io.h"
#include "common/report/eval_format.h"

namespace uavloc {
namespace {

// A policy whose drones follow a script: action(step, drone).
class ScriptedPolicy final : public Policy {
 public:
  using Script = std::function<int(int step, int drone, const DroneContext&)>;
  explicit ScriptedPolicy(Script s) : script_(std::move(s)) {}
  std::string name() const override { return "scripted"; }
  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    for (int i = 0; i < envs * drones; ++i) {
      actions[i] = script_(ctx[i].reading->step, i % drones, ctx[i]);
    }
  }

 private:
  Script script_;
};

// A 3 x 12 corridor (free middle row), target at the east end.
Scenario Corridor(const std::string& layout) {
  Scenario s;
  s.name = layout + "_corridor";
  s.layout = layout;
  s.grid = ParseLayoutRows({"############", "............", "############"}, s.name);
  s.target = {1, 11};
  s.starts = {{1, 0}, {1, 1}};
  return s;
}

constexpr int kE = 2, kW = 6, kN = 0;

// GIVEN known counts WHEN the Wilson 95% interval is computed THEN it matches
// the hand-computed score interval (z = 1.96).
TEST(Evaluate, WilsonIntervalMatchesHandComputedValues) {
  struct {
    int s, n;
    double lo, hi;
  } cases[] = {{90, 100, 0.8256327, 0.9447715},
               {0, 10, 0.0, 0.2775402},
               {10, 10, 0.7224598, 1.0},
               {1, 2, 0.0945287, 0.9054713}};
  for (const auto& c : cases) {
    double lo = -1, hi = -1;
    WilsonInterval(c.s, c.n, &lo, &hi);
    EXPECT_NEAR(lo, c.lo, 1e-6) << c.s << "/" << c.n;
    EXPECT_NEAR(hi, c.hi, 1e-6) << c.s << "/" << c.n;
  }
}

// GIVEN three episodes (two successes) WHEN summarised THEN avg steps is the
// mean over successes only (the paper's definition) and the rest follow.
TEST(Evaluate, SummaryUsesSuccessfulEpisodesForSteps) {
  std::vector<EpisodeResult> eps(3);
  eps[0].success = true, eps[0].steps = 10, eps[0].oracle = 5, eps[0].redundancy = 0.2;
  eps[1].success = true, eps[1].steps = 30, eps[1].oracle = 10, eps[1].crashes = 1;
  eps[2].success = false, eps[2].steps = 1000, eps[2].oracle = 4, eps[2].crashes = 2;
  const EvalSummary s = Summarize(eps);
  EXPECT_EQ(s.episodes, 3);
  EXPECT_EQ(s.successes, 2);
  EXPECT_DOUBLE_EQ(s.success_rate, 2.0 / 3);
  EXPECT_DOUBLE_EQ(s.avg_steps, 20.0);
  EXPECT_DOUBLE_EQ(s.steps_over_oracle, (2.0 + 3.0) / 2);
  EXPECT_DOUBLE_EQ(s.crashes_per_episode, 1.0);
  EXPECT_DOUBLE_EQ(s.redundancy, 0.2 / 3);
  double lo, hi;
  WilsonInterval(2, 3, &lo, &hi);
  EXPECT_DOUBLE_EQ(s.wilson_low, lo);
  EXPECT_DOUBLE_EQ(s.wilson_high, hi);
}

// GIVEN heard episodes whose approach is 1 + 2 c steps (c: the hearing drone's
// Chebyshev distance to the target) and a failure WHEN their phases are
// printed THEN the fit finds a = 1, b = 2 over the successes only.
TEST(Evaluate, PhasesFitTheApproachOnTheHearingDistance) {
  EvalReport r;
  r.policy = "fit", r.drones = 2;
  for (int c : {2, 4, 6}) {
    EpisodeResult e;
    e.success = true, e.first_heard = 10, e.heard_chebyshev = c, e.steps = 10 + 1 + 2 * c;
    r.episodes.push_back(e);
  }
  EpisodeResult lost;
  lost.first_heard = 3, lost.heard_chebyshev = 1, lost.steps = 400;
  r.episodes.push_back(lost);
  EXPECT_EQ(FormatPhases(r),
            "phases fit: drones 2, steps to the first hearing 10.00, after it 9.00 (3 successful "
            "episodes heard; 0 needed over 20 steps after); after ~ 1.00 + 2.00 x the hearing "
            "drone's Chebyshev distance to the target (mean 4.00)");
}

// GIVEN scripted policies on corridors WHEN evaluated THEN steps, success,
// crashes and redundancy are what the script implies, and layouts are grouped.
TEST(Evaluate, ScriptedEpisodesGiveExactMetrics) {
  proto::EnvConfig env;
  env.set_max_steps(10);
  const std::vector<Scenario> maps = {Corridor("b"), Corridor("a")};
  // East all the way: localized at column 8 (d = 3, clear line of sight).
  ScriptedPolicy east([](int, int, const DroneContext&) { return kE; });
  EvalReport r = Evaluate(east, maps, 1, env, /*record_paths=*/true);
  ASSERT_EQ(r.episodes.size(), 2u);
  EXPECT_TRUE(r.episodes[0].success);
  EXPECT_EQ(r.episodes[0].steps, 8);
  EXPECT_EQ(r.episodes[0].oracle, 8);
  EXPECT_EQ(r.episodes[0].crashes, 0);
  EXPECT_DOUBLE_EQ(r.episodes[0].redundancy, 0.0);
  EXPECT_EQ(r.episodes[0].paths.at(0).size(), 9u);
  // s > 0 first at column 6 (d = 5 < the weak radius 6): 6 steps, then 2.
  EXPECT_EQ(r.episodes[0].first_heard, 6);
  EXPECT_EQ(FormatPhases(r),
            "phases scripted: drones 1, steps to the first hearing 6.00, after it 2.00 "
            "(2 successful episodes heard; 0 needed over 20 steps after)");
  EXPECT_EQ(r.episodes[0].heard_chebyshev, 5);
  EXPECT_DOUBLE_EQ(r.overall.avg_steps, 8.0);
  EXPECT_DOUBLE_EQ(r.overall.steps_over_oracle, 1.0);
  ASSERT_EQ(r.per_layout.size(), 2u);
  EXPECT_EQ(r.per_layout[0].first, "a");  // sorted by layout name
  EXPECT_EQ(r.per_layout[1].second.episodes, 1);

  // North into the wall: one crash, the episode ends after one step.
  ScriptedPolicy north([](int, int, const DroneContext&) { return kN; });
  r = Evaluate(north, maps, 1, env);
  EXPECT_FALSE(r.episodes[0].success);
  EXPECT_EQ(r.episodes[0].steps, 1);
  EXPECT_EQ(r.episodes[0].crashes, 1);
  EXPECT_DOUBLE_EQ(r.overall.crashes_per_episode, 1.0);

  // East, west, east, ...: every move after the first revisits; truncated at 10.
  ScriptedPolicy shuttle([](int step, int, const DroneContext&) { return step % 2 ? kW : kE; });
  r = Evaluate(shuttle, maps, 1, env);
  EXPECT_FALSE(r.episodes[0].success);
  EXPECT_EQ(r.episodes[0].steps, 10);
  EXPECT_DOUBLE_EQ(r.episodes[0].redundancy, 9.0 / 10);
  EXPECT_EQ(r.overall.successes, 0);
  EXPECT_DOUBLE_EQ(r.overall.avg_steps, 0.0);
}

// GIVEN two drones in a corridor WHEN map sharing is on, off or delayed THEN a
// peer's visits reach the other replica at once, never, or `delay` steps late.
TEST(Evaluate, MapDeltasRespectShareAndDelay) {
  // Drone 0 starts at (1,0) and crashes west on the border at step 1; drone 1
  // flies east. Drone 1 never visits (1,0), so its replica knows that cell
  // only from drone 0's MapDelta (sent with the reset).
  proto::EnvConfig env;
  int seen = -1;
  ScriptedPolicy p([&](int step, int drone, const DroneContext& c) {
    if (drone == 1 && seen < 0 && c.replica->TotalVisits({1, 0}) > 0) seen = step;
    return drone == 1 ? kE : kW;  // drone 0 turns back west: crashes on the border
  });
  auto run = [&](bool share, int delay, float drop = 0) {
    proto::EnvConfig e = env;
    e.set_max_steps(6);
    e.set_share_map(share);
    e.set_map_delta_delay(delay);
    e.set_map_delta_drop(drop);
    e.set_map_full_sync_every(0);
    seen = -1;
    Evaluate(p, {Corridor("a")}, 2, e);
    return seen;
  };
  EXPECT_EQ(run(true, 0), 0);         // merged right after the reset
  EXPECT_EQ(run(false, 0), -1);       // never shared
  EXPECT_EQ(run(true, 2), 2);         // sent at reset, delivered after step 2
  EXPECT_EQ(run(true, 0, 1.0f), -1);  // every delta lost
}

// GIVEN a report WHEN printed THEN the table has a header and a row, and the
// JSON object carries the keys scripts rely on (DESIGN §5).
TEST(Evaluate, ReportTableAndJsonCarryTheMetrics) {
  proto::EnvConfig env;
  env.set_max_steps(10);
  ScriptedPolicy east([](int, int, const DroneContext&) { return kE; });
  const EvalReport r = Evaluate(east, {Corridor("a")}, 1, env);
  const std::string table = FormatEvalTable({r});
  EXPECT_NE(table.find("success %"), std::string::npos);
  EXPECT_NE(table.find("scripted"), std::string::npos);
  EXPECT_NE(FormatLayoutTable(r).find("a "), std::string::npos);
  const std::string json = EvalReportJson(r, "corridor");
  for (const char* key :
       {"\"episodes\":1", "\"successes\":1", "\"success_rate\":1", "\"avg_steps\":8",
        "\"wilson_low\":", "\"wilson_high\":", "\"steps_over_oracle\":1",
        "\"crashes_per_episode\":0", "\"redundancy\":0", "\"per_layout\":{\"a\":{",
        "\"policy\":\"scripted\"", "\"drones\":1"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  }
  EXPECT_EQ(json.front(), '{');
  EXPECT_EQ(json.back(), '}');
  // With episodes (`uavloc eval --json --episodes`): each one's result, for
  // paired comparisons on the same scenarios.
  EXPECT_EQ(json.find("episode_results\":[{"), std::string::npos) << json;
  const std::string with = EvalReportJson(r, "corridor", true);
  EXPECT_NE(with.find("\"episode_results\":[{\"scenario\":\"a_corridor\""), std::string::npos)
      << with;
  EXPECT_NE(with.find("\"steps\":8"), std::string::npos) << with;
}

}  // namespace
}  // namespace uavloc
