#include "common/config.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace uavloc {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    LoadConfig(path, overrides);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsMatchDesign) {
  const proto::Config c = LoadConfig("");
  EXPECT_EQ(c.env().max_steps(), 1000);
  EXPECT_FLOAT_EQ(c.env().signal().weak_radius(), 6.f);
  EXPECT_FLOAT_EQ(c.env().reward().crash(), -50.f);
  EXPECT_FLOAT_EQ(c.env().reward().success(), 1000.f);
  EXPECT_FLOAT_EQ(c.learner().gamma(), 0.99f);
  EXPECT_FLOAT_EQ(c.learner().gae_lambda(), 0.95f);
  EXPECT_EQ(c.learner().lstm_hidden(), 256);
  EXPECT_EQ(c.topology().vendor(), proto::INPROC);
  EXPECT_EQ(c.learner().threads(), 0);  // every core
  EXPECT_EQ(c.learner().parallel_parts(), 2);
  EXPECT_EQ(c.learner().imitation_coef(), 0.f);  // off: pure PPO
  EXPECT_EQ(c.learner().imitation_env_steps(), 0);
}

TEST(Config, OverridesSetNestedFieldsAndEnums) {
  // GIVEN a file and overrides, WHEN loaded, THEN the overrides win.
  const auto path = WriteTemp("ok.textproto", "seed: 7\nlearner { epochs: 3 }\n");
  const proto::Config c = LoadConfig(path, {"topology.vendor=cyclonedds", "learner.epochs=5",
                                            "logging.run_dir=/tmp/x y", "seed=9"});
  EXPECT_EQ(c.topology().vendor(), proto::CYCLONEDDS);
  EXPECT_EQ(c.learner().epochs(), 5);
  EXPECT_EQ(c.logging().run_dir(), "/tmp/x y");
  EXPECT_EQ(c.seed(), 9u);
}

TEST(Config, ErrorsNameFileLineAndField) {
  struct Case {
    const char* text;
    std::vector<std::string> overrides;
    const char* expect;  // substring of the error
  };
  const Case cases[] = {
      {"learner { epochz: 3 }\n", {}, "bad.textproto:1:"},
      {"learner { epochz: 3 }\n", {}, "epochz"},
      {"seed: 1\nlearner {\n  gamma: 1.5\n}\n", {}, "bad.textproto:3: field learner.gamma"},
      {"topology { vendor: ZMQ }\n", {}, "ZMQ"},
      {"", {"topology.vendor=zmq"}, "allowed values are INPROC, FASTDDS, CYCLONEDDS"},
      {"", {"learner.nope=1"}, "no field 'nope' in LearnerConfig"},
      {"", {"learner.epochs=abc"}, "not a valid int32"},
      {"", {"learner"}, "expected field.path=value"},
      {"", {"topology.drones_per_world=33"}, "topology.drones_per_world out of range (allowed: 1..32)"},
      {"", {"topology.drones_per_world=0"}, "topology.drones_per_world out of range (allowed: 1..32)"},
      {"", {"learner.seq_len=33"}, "learner.seq_len"},
      {"", {"topology.domain_id=300"}, "0..232"},
      {"", {"learner.threads=-1"}, "field learner.threads out of range (allowed: 0..256, 0 = one per hardware thread)"},
      {"", {"learner.parallel_parts=0"}, "field learner.parallel_parts out of range (allowed: 1..64)"},
      {"", {"env.radio.path_loss_exponent=9"}, "env.radio.path_loss_exponent out of range (allowed: 1..6)"},
      {"", {"env.radio.sensitivity_dbm=-30"}, "below env.radio.tx_power_dbm - env.radio.path_loss_1m_db"},
      {"env {\n  belief_inputs: true\n}\n", {}, "bad.textproto:2: field env.belief_inputs needs env.coverage_inputs"},
      {"env {\n  mask_peer_moves: true\n}\n", {}, "bad.textproto:2: field env.mask_peer_moves needs env.mask_drone_cells: true"},
      {"", {"env.mask_peer_moves=true"}, "field env.mask_peer_moves needs env.mask_drone_cells"},
      {"", {"env.mask_drone_cells=true", "env.mask_seal_corridors=true"},
       "field env.mask_seal_corridors needs env.mask_peer_moves"},
      {"", {"env.input_searcher_joint=true"}, "field env.input_searcher_joint needs env.belief_inputs"},
      {"", {"env.joint_belief_inputs=true"}, "field env.joint_belief_inputs needs env.belief_inputs"},
      {"", {"env.coverage_inputs=true", "env.belief_inputs=true", "env.joint_belief_inputs=true",
            "env.input_searcher_joint=true"},
       "field env.joint_belief_inputs excludes env.input_searcher_joint (allowed: at most one of them true)"},
      {"", {"learner.imitate_joint_plan=true"},
       "field learner.imitate_joint_plan needs env.joint_belief_inputs: true"},
      {"", {"eval.suite=TRAIN"}, "field eval.suite out of range (allowed: TEST, TEST_LARGE, TEST_RADIO, TEST_MULTI, TEST_MOVING, VAL or PAPER_TRAIN)"},
      {"", {"learner.imitation_coef=-0.5"}, "field learner.imitation_coef out of range (allowed: >= 0 (0 = off))"},
      {"", {"learner.imitation_env_steps=-1"}, "field learner.imitation_env_steps out of range (allowed: >= 0)"},
      {"learner {\n  imitation_coef: 1\n  imitation_env_steps: 100\n}\n", {},
       "bad.textproto:2: field learner.imitation_coef > 0 needs env.belief_inputs: true"},
      {"env {\n  coverage_inputs: true\n  belief_inputs: true\n}\nlearner { imitation_coef: 1 }\n", {},
       "bad.textproto:5: field learner.imitation_coef > 0 needs learner.imitation_env_steps > 0"},
  };
  for (const Case& c : cases) {
    const auto path = WriteTemp("bad.textproto", c.text);
    const std::string err = ErrorOf(path, c.overrides);
    EXPECT_NE(err.find(c.expect), std::string::npos) << "text: " << c.text << "\nerror: " << err;
  }
  EXPECT_NE(ErrorOf("/nonexistent/x.textproto").find("cannot open"), std::string::npos);
}

TEST(Config, ShippedConfigsLoad) {
  // Every ready config in deploy/configs must load and validate.
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(UAVLOC_SOURCE_DIR) + "/deploy/configs")) {
    if (e.path().extension() != ".textproto") continue;
    EXPECT_NO_THROW(LoadConfig(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 6);  // single, two_drones, drones_4, drones_8, paper, feedforward, loopback_*
  EXPECT_EQ(LoadConfig(std::string(UAVLOC_SOURCE_DIR) + "/deploy/configs/drones_8.textproto")
                .topology().drones_per_world(), 8);
}

TEST(Config, SwarmsUpToThirtyTwoDrones) {
  // GIVEN the cap kMaxDronesPerWorld, WHEN 16 or 32 drones are asked for, THEN they load.
  EXPECT_EQ(kMaxDronesPerWorld, 32);
  EXPECT_EQ(LoadConfig("", {"topology.drones_per_world=16"}).topology().drones_per_world(), 16);
  EXPECT_EQ(LoadConfig("", {"topology.drones_per_world=32"}).topology().drones_per_world(), 32);
  // AND one more is refused naming the field and the allowed range.
  EXPECT_NE(ErrorOf("", {"topology.drones_per_world=33"})
                .find("topology.drones_per_world out of range (allowed: 1..32)"),
            std::string::npos);
}

TEST(Config, ResolvedTextRoundTrips) {
  const proto::Config c = LoadConfig("", {"learner.epochs=7"});
  const std::string text = ResolvedConfigText(c);
  EXPECT_NE(text.find("max_steps: 1000"), std::string::npos);
  const auto path = WriteTemp("resolved.textproto", text);
  EXPECT_EQ(LoadConfig(path).learner().epochs(), 7);
}

}  // namespace
}  // namespace uavloc
