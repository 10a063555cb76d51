// common/config_diff.h (DifferingFields, DescribeDifferences) and
// agent/learned/trained_config.h (CompareTrainedEnv): which env fields differ
// by value, under which path, and whether a difference is the drone's (what
// the network sees), the world's, or training-only and ignored.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "agent/learned/trained_config.h"
#include "common/config_diff.h"
#include "common/proto/config.pb.h"

namespace uavloc {
namespace {

std::vector<std::string> Paths(const std::vector<FieldDifference>& diffs) {
  std::vector<std::string> paths;
  for (const FieldDifference& d : diffs) paths.push_back(d.path);
  std::sort(paths.begin(), paths.end());
  return paths;
}

// GIVEN one env with nothing set and one with several fields (top-level and
// nested) set explicitly to their defaults WHEN compared THEN nothing differs:
// proto2 presence is not a setting.
TEST(ConfigDiff, UnsetAndExplicitlyDefaultAreNoDifference) {
  proto::EnvConfig unset, defaults;
  defaults.set_max_steps(1000);
  defaults.set_input_searcher("belief");
  defaults.set_map_delta_drop(0.0f);
  defaults.set_targets(1);
  defaults.mutable_radio()->set_enabled(false);
  defaults.mutable_radio()->set_path_loss_1m_db(40.0f);
  defaults.mutable_reward();  // present, but every field at its default
  EXPECT_TRUE(DifferingFields(unset, defaults, "env").empty());
  EXPECT_TRUE(DifferingFields(defaults, unset, "env").empty());
}

// GIVEN env.radio.enabled set in one env only WHEN compared THEN exactly that
// field is reported, with its full path and both values in text format.
TEST(ConfigDiff, NestedFieldIsReportedWithPathAndBothValues) {
  proto::EnvConfig a, b;
  b.mutable_radio()->set_enabled(true);
  const std::vector<FieldDifference> diffs = DifferingFields(a, b, "env");
  ASSERT_EQ(diffs.size(), 1u);
  EXPECT_EQ(diffs[0].path, "env.radio.enabled");
  EXPECT_EQ(diffs[0].first, "false");
  EXPECT_EQ(diffs[0].second, "true");
}

// GIVEN an empty prefix WHEN compared THEN paths start at the field name; and
// string values are quoted as text format quotes them.
TEST(ConfigDiff, EmptyPrefixStartsAtTheFieldNameAndStringsAreQuoted) {
  proto::EnvConfig a, b;
  b.set_input_searcher("bayes");
  b.mutable_radio()->set_enabled(true);
  const std::vector<FieldDifference> diffs = DifferingFields(a, b, "");
  EXPECT_EQ(Paths(diffs), (std::vector<std::string>{"input_searcher", "radio.enabled"}));
  for (const FieldDifference& d : diffs) {
    if (d.path != "input_searcher") continue;
    EXPECT_EQ(d.first, "\"belief\"");
    EXPECT_EQ(d.second, "\"bayes\"");
  }
}

// GIVEN differences inside env.reward and env.radio WHEN env.reward is
// skipped THEN nothing below it is reported; skipping a leaf skips that leaf.
TEST(ConfigDiff, SkipPrefixesSkipWholeSubtrees) {
  proto::EnvConfig a, b;
  b.mutable_reward()->set_crash(-10.0f);
  b.mutable_reward()->set_success(5.0f);
  b.mutable_radio()->set_enabled(true);
  b.mutable_radio()->set_noise_std_db(3.0f);
  EXPECT_EQ(Paths(DifferingFields(a, b, "env")),
            (std::vector<std::string>{"env.radio.enabled", "env.radio.noise_std_db",
                                      "env.reward.crash", "env.reward.success"}));
  EXPECT_EQ(Paths(DifferingFields(a, b, "env", {"env.reward"})),
            (std::vector<std::string>{"env.radio.enabled", "env.radio.noise_std_db"}));
  EXPECT_EQ(Paths(DifferingFields(a, b, "env", {"env.reward", "env.radio.enabled"})),
            (std::vector<std::string>{"env.radio.noise_std_db"}));
  // A skip path is matched whole, not as a string prefix of a sibling's name.
  EXPECT_EQ(Paths(DifferingFields(a, b, "env", {"env.rad"})).size(), 4u);
}

// GIVEN messages of two types WHEN compared THEN it throws naming both.
TEST(ConfigDiff, MessagesOfDifferentTypesThrow) {
  proto::EnvConfig env;
  proto::RadioConfig radio;
  try {
    DifferingFields(env, radio, "env");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("EnvConfig"), std::string::npos) << what;
    EXPECT_NE(what.find("RadioConfig"), std::string::npos) << what;
  }
}

// GIVEN two differences WHEN described THEN "path: X (first) vs Y (second)"
// joined by "; "; no differences describe as the empty string.
TEST(ConfigDiff, DescribeDifferencesNamesBothSides) {
  const std::vector<FieldDifference> diffs = {{"env.radio.enabled", "true", "false"},
                                              {"env.input_searcher", "\"bayes\"", "\"belief\""}};
  EXPECT_EQ(DescribeDifferences(diffs, "trained", "here"),
            "env.radio.enabled: true (trained) vs false (here); "
            "env.input_searcher: \"bayes\" (trained) vs \"belief\" (here)");
  EXPECT_EQ(DescribeDifferences({}, "trained", "here"), "");
}

// GIVEN a run env with another belief-input searcher WHEN compared with the
// training env THEN it is a drone difference, trained value first, and the
// world has none.
TEST(TrainedEnv, InputSearcherIsTheDrone) {
  proto::EnvConfig trained, run;
  trained.set_input_searcher("bayes");
  const TrainedEnvDiff d = CompareTrainedEnv(trained, run);
  EXPECT_EQ(Paths(d.drone), (std::vector<std::string>{"env.input_searcher"}));
  EXPECT_TRUE(d.world.empty()) << DescribeDifferences(d.world, "trained", "run");
  for (const FieldDifference& f : d.drone) {
    if (f.path != "env.input_searcher") continue;
    EXPECT_EQ(f.first, "\"bayes\"");
    EXPECT_EQ(f.second, "\"belief\"");
  }
}

// GIVEN a run env whose input groups differ from the training env's WHEN
// compared THEN nothing is reported: a loaded model's input groups follow from
// its input width, whatever the config says.
TEST(TrainedEnv, InputGroupsAreNotADifference) {
  proto::EnvConfig trained, run;
  trained.set_coverage_inputs(true);
  trained.set_belief_inputs(true);
  run.set_neighbour_inputs(true);
  run.set_joint_belief_inputs(true);
  const TrainedEnvDiff d = CompareTrainedEnv(trained, run);
  EXPECT_TRUE(d.drone.empty()) << DescribeDifferences(d.drone, "trained", "run");
  EXPECT_TRUE(d.world.empty()) << DescribeDifferences(d.world, "trained", "run");
}

// GIVEN each of the other drone settings (joint plans, masks, shared
// readings) changed alone WHEN compared THEN it lands in drone, not world.
TEST(TrainedEnv, EveryMaskJointPlanAndSharedReadingsIsTheDrone) {
  using Setter = void (proto::EnvConfig::*)(bool);
  const std::pair<const char*, Setter> fields[] = {
      {"env.input_searcher_joint", &proto::EnvConfig::set_input_searcher_joint},
      {"env.mask_drone_cells", &proto::EnvConfig::set_mask_drone_cells},
      {"env.mask_peer_moves", &proto::EnvConfig::set_mask_peer_moves},
      {"env.mask_seal_corridors", &proto::EnvConfig::set_mask_seal_corridors},
      {"env.share_readings", &proto::EnvConfig::set_share_readings},
  };
  for (const auto& [path, set] : fields) {
    proto::EnvConfig trained, run;
    (run.*set)(true);
    const TrainedEnvDiff d = CompareTrainedEnv(trained, run);
    EXPECT_EQ(Paths(d.drone), (std::vector<std::string>{path})) << path;
    EXPECT_TRUE(d.world.empty()) << path;
  }
}

// GIVEN a run env with the radio on, three targets and dropped MapDeltas WHEN
// compared THEN all three are world differences and the drone is unchanged.
TEST(TrainedEnv, RadioTargetsAndDeltaDropAreTheWorld) {
  proto::EnvConfig trained, run;
  run.mutable_radio()->set_enabled(true);
  run.set_targets(3);
  run.set_map_delta_drop(0.25f);
  const TrainedEnvDiff d = CompareTrainedEnv(trained, run);
  EXPECT_TRUE(d.drone.empty()) << DescribeDifferences(d.drone, "trained", "run");
  EXPECT_EQ(Paths(d.world), (std::vector<std::string>{"env.map_delta_drop", "env.radio.enabled",
                                                      "env.targets"}));
}

// GIVEN envs that differ only in reward shaping and generated-map sizes WHEN
// compared THEN nothing is reported: those shape learning, not acting.
TEST(TrainedEnv, RewardAndTrainingOnlyFieldsAreIgnored) {
  proto::EnvConfig trained, run;
  trained.mutable_reward()->set_success(1.0f);
  trained.mutable_reward()->set_crash(-1.0f);
  run.mutable_reward()->set_proximity_radius(9.0f);
  run.set_train_max_rows(128);
  run.set_train_layout_pool(7);
  run.set_paper_switch_every(3);
  const TrainedEnvDiff d = CompareTrainedEnv(trained, run);
  EXPECT_TRUE(d.drone.empty()) << DescribeDifferences(d.drone, "trained", "run");
  EXPECT_TRUE(d.world.empty()) << DescribeDifferences(d.world, "trained", "run");
}

// GIVEN one drone and one world difference plus an ignored one WHEN compared
// THEN each lands on its side, once.
TEST(TrainedEnv, MixedDifferencesSplitBetweenDroneAndWorld) {
  proto::EnvConfig trained, run;
  trained.set_share_readings(true);
  run.set_max_steps(200);
  run.set_train_max_rows(100);
  const TrainedEnvDiff d = CompareTrainedEnv(trained, run);
  EXPECT_EQ(Paths(d.drone), (std::vector<std::string>{"env.share_readings"}));
  EXPECT_EQ(Paths(d.world), (std::vector<std::string>{"env.max_steps"}));
}

}  // namespace
}  // namespace uavloc
