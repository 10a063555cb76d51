// End-to-end on a tiny budget (cleanrl habit): the in-process trainer runs,
// is deterministic for a seed, and resumes bit-identically from a checkpoint.
#include "trainer/ppo_trainer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "common/config.h"
#include "trainer/evaluate.h"
#include "world/suites.h"

namespace uavloc {
namespace {

proto::Config Tiny(const std::string& name, int64_t total, std::vector<std::string> more = {}) {
  std::vector<std::string> o = {"topology.envs_per_world=4", "learner.rollout_steps=16",
                                "learner.seq_len=8", "learner.epochs=2", "learner.minibatches=2",
                                "learner.lstm_hidden=16", "learner.head_hidden=8",
                                "learner.total_env_steps=" + std::to_string(total),
                                "logging.checkpoint_every_env_steps=128", "eval.every_env_steps=0",
                                "eval.max_scenarios=2", "env.train_layout_pool=4",
                                "env.train_max_rows=24", "env.train_max_cols=32",
                                "logging.quiet=true", "logging.run_dir=" + ::testing::TempDir(),
                                "logging.run_name=" + name};
  o.insert(o.end(), more.begin(), more.end());
  return LoadConfig("", o);
}

std::vector<float> Weights(const PpoTrainer& t) {
  const auto& p = t.network().param_vector();
  return {p.data(), p.data() + p.size()};
}

TEST(PpoTrainer, SameSeedSameWeights) {
  PpoTrainer a(Tiny("det_a", 256), ""), b(Tiny("det_b", 256), "");
  a.Run();
  b.Run();
  EXPECT_EQ(a.env_steps(), 256);
  const auto wa = Weights(a), wb = Weights(b);
  ASSERT_EQ(wa.size(), wb.size());
  EXPECT_EQ(0, std::memcmp(wa.data(), wb.data(), wa.size() * sizeof(float)));
  EXPECT_TRUE(std::filesystem::exists(a.run_dir() + "/policy.pb"));
  EXPECT_TRUE(std::filesystem::exists(a.run_dir() + "/metrics.csv"));
}

// GIVEN a run whose last periodic evaluation falls on its last step WHEN the
// run ends (`uavloc train` evaluates once more) THEN that evaluation is reused:
// eval.csv holds one row per evaluation point, not the last one twice; off
// the period, the final evaluation adds its row.
TEST(PpoTrainer, FinalEvaluationReusesTheLastPeriodicOne) {
  auto rows = [](const PpoTrainer& t) {
    std::ifstream f(t.run_dir() + "/eval.csv");
    int n = 0;
    for (std::string line; std::getline(f, line);) n += !line.empty();
    return n - 1;  // the header
  };
  PpoTrainer on(Tiny("final_on", 128, {"eval.every_env_steps=64"}), "");
  on.Run();
  ASSERT_EQ(rows(on), 2);
  const EvalSummary last = on.FinalEvaluation();
  EXPECT_EQ(rows(on), 2);
  EXPECT_EQ(last.episodes, 2);
  PpoTrainer off(Tiny("final_off", 192, {"eval.every_env_steps=128"}), "");  // eval at 128
  off.Run();
  ASSERT_EQ(rows(off), 1);
  off.FinalEvaluation();
  EXPECT_EQ(rows(off), 2);
}

// GIVEN a 3-drone run evaluating on the authors' maps, whose scenarios have
// one or two starts WHEN it evaluates THEN it runs them as `uavloc eval
// --drones 3` does — their starts kept, more added — instead of stopping the
// run with "3 drones but the scenario has 2 starts".
TEST(PpoTrainer, EvaluatesASwarmOnMapsWithFewerStarts) {
  const proto::Config c = Tiny("paper_three", 128, {"topology.drones_per_world=3",
                                                    "eval.every_env_steps=128",
                                                    "eval.suite=PAPER_TRAIN"});
  const std::vector<Scenario> plain = LoadSuite(proto::PAPER_TRAIN);
  const std::vector<Scenario> loaded = LoadEvalScenarios(c);
  ASSERT_EQ(loaded.size(), 2u);
  for (size_t i = 0; i < loaded.size(); ++i) {
    ASSERT_LT(plain[i].starts.size(), 3u);
    ASSERT_EQ(loaded[i].starts.size(), 3u);
    for (size_t k = 0; k < plain[i].starts.size(); ++k)
      EXPECT_EQ(loaded[i].starts[k], plain[i].starts[k]);
  }
  PpoTrainer t(c, "");
  t.Run();
  EXPECT_EQ(t.FinalEvaluation().episodes, 2);
}

TEST(PpoTrainer, WeightsChangeWithTraining) {
  PpoTrainer fresh(Tiny("fresh", 0), ""), trained(Tiny("trained", 128), "");
  trained.Run();
  const auto w0 = Weights(fresh), w1 = Weights(trained);
  double diff = 0;
  for (size_t i = 0; i < w0.size(); ++i) diff += std::abs(w0[i] - w1[i]);
  EXPECT_GT(diff, 1e-3);
}

// GIVEN a run interrupted after its first checkpoint, WHEN it is resumed to the
// same budget, THEN its weights equal an uninterrupted run's bit for bit.
TEST(PpoTrainer, ResumeIsBitIdentical) {
  PpoTrainer whole(Tiny("whole", 384), "");
  whole.Run();
  std::string dir;
  {
    PpoTrainer first(Tiny("part", 128), "");
    first.Run();
    dir = first.run_dir();
  }
  PpoTrainer resumed(Tiny("part", 384), dir);
  EXPECT_EQ(resumed.env_steps(), 128);
  resumed.Run();
  const auto a = Weights(whole), b = Weights(resumed);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(float)));
}

// GIVEN one drone with the belief inputs (the searcher's move among its
// inputs), WHEN it trains 30 small updates with the imitation term (a high
// learning rate keeps the run short), THEN the share of its greedy moves that
// are the searcher's rises from about a third to nearly all, while a run
// without the term stays far below; metrics.csv has the term's columns.
TEST(PpoTrainer, ImitationRaisesAgreementWithTheSearcher) {
  auto run = [](const std::string& name, const std::string& coef, std::vector<double>* agreement) {
    PpoTrainer t(Tiny(name, 0,
                      {"topology.envs_per_world=8", "learner.epochs=4",
                       "logging.checkpoint_every_env_steps=0", "env.coverage_inputs=true",
                       "env.belief_inputs=true", "learner.mask_blocked_actions=true",
                       "learner.learning_rate=0.01", "learner.imitation_coef=" + coef,
                       "learner.imitation_env_steps=1000000"}),
                 "");
    for (int u = 0; u < 30; ++u) agreement->push_back(t.Update().loss.teacher_agreement);
    return t.run_dir();
  };
  auto last5 = [](const std::vector<double>& v) {
    double sum = 0;
    for (size_t i = v.size() - 5; i < v.size(); ++i) sum += v[i];
    return sum / 5;
  };
  std::vector<double> with, without;
  const std::string dir = run("imitation_on", "1", &with);
  // A vanishing coefficient: the term pulls nothing, its statistics are measured.
  run("imitation_off", "1e-9", &without);
  const double start = with.front(), end = last5(with), baseline = last5(without);
  EXPECT_LT(start, 0.5);  // the first update's mean, already learning
  EXPECT_GT(end, 0.9) << "start " << start;
  EXPECT_GT(end, start + 0.4);
  EXPECT_LT(baseline, 0.5) << "without the term";
  EXPECT_GT(baseline, 0.02) << "measured, not left at 0";
  std::ifstream csv(dir + "/metrics.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find("charts/teacher_agreement"), std::string::npos) << header;
  EXPECT_NE(header.find("losses/imitation_loss"), std::string::npos) << header;
}

// GIVEN a run with the imitation term, WHEN it evaluates THEN its directory
// gets the agreement curve beside the evaluation curves, titled by the eval
// suite; a run without the term gets no agreement curve.
TEST(PpoTrainer, ImitationRunsDrawTheAgreementCurve) {
  auto dir_after = [](const std::string& name, std::vector<std::string> more) {
    more.insert(more.end(), {"env.coverage_inputs=true", "env.belief_inputs=true",
                             "eval.suite=VAL", "logging.checkpoint_every_env_steps=0"});
    PpoTrainer t(Tiny(name, 0, more), "");
    for (int u = 0; u < 3; ++u) t.Update();
    t.FinalEvaluation();
    return t.run_dir();
  };
  auto read = [](const std::string& path) {
    std::ifstream f(path);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  const std::string on = dir_after(
      "curve_on", {"learner.imitation_coef=1", "learner.imitation_env_steps=1000"});
  const std::string svg = read(on + "/teacher_agreement.svg");
  EXPECT_NE(svg.find("belief inputs"), std::string::npos) << svg.substr(0, 300);
  EXPECT_NE(read(on + "/avg_steps.svg").find("on val"), std::string::npos);
  const std::string off = dir_after("curve_off", {});
  EXPECT_TRUE(read(off + "/teacher_agreement.svg").empty());
  EXPECT_FALSE(read(off + "/avg_steps.svg").empty());
}

TEST(PpoTrainer, ResumeFromMissingDirIsAClearError) {
  try {
    PpoTrainer t(Tiny("x", 128), "/nonexistent/run");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/run"), std::string::npos);
  }
}

}  // namespace
}  // namespace uavloc
