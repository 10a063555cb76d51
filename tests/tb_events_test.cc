// TensorBoard event files (common/report/tb_events.h) read back: framing, CRCs and
// the scalars a run directory's RunLog writes.
#include "common/report/tb_events.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "trainer/run_log.h"

namespace uavloc {
namespace {
namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("uavloc_tb_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<fs::path> EventFiles(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("events.out.tfevents.", 0) == 0) out.push_back(e.path());
  return out;
}

TEST(TbEvents, Crc32cMatchesTheCastagnoliCheckValue) {
  // GIVEN the standard check input THEN the standard CRC-32C check value
  EXPECT_EQ(Crc32c("123456789", 9), 0xE3069283u);
  EXPECT_EQ(Crc32c("", 0), 0u);
}

TEST(TbEvents, WrittenScalarsReadBack) {
  // GIVEN a writer WHEN two steps of scalars are written
  const fs::path dir = FreshDir("scalars");
  std::string path;
  {
    EventFileWriter w(dir.string());
    path = w.path();
    w.Scalars(64, {{"charts/success_rate", 0.25}, {"losses/entropy", 2.0}});
    w.Scalars(128, {{"charts/success_rate", 0.5}});
  }
  // THEN the file starts with the version event, then the scalars in order
  const std::vector<tensorboard::Event> e = ReadEventFile(path);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].file_version(), "brain.Event:2");
  EXPECT_GT(e[0].wall_time(), 1.6e9);
  EXPECT_EQ(e[1].step(), 64);
  ASSERT_EQ(e[1].summary().value_size(), 2);
  EXPECT_EQ(e[1].summary().value(0).tag(), "charts/success_rate");
  EXPECT_FLOAT_EQ(e[1].summary().value(0).simple_value(), 0.25f);
  EXPECT_EQ(e[2].step(), 128);
  EXPECT_FLOAT_EQ(e[2].summary().value(0).simple_value(), 0.5f);
  fs::remove_all(dir);
}

TEST(TbEvents, CorruptRecordIsRefused) {
  // GIVEN an event file WHEN one data byte is flipped THEN reading names the bad record
  const fs::path dir = FreshDir("corrupt");
  std::string path;
  {
    EventFileWriter w(dir.string());
    path = w.path();
    w.Scalars(1, {{"x", 1.0}});
  }
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(-6, std::ios::end);
  f.put('\x7f');
  f.close();
  try {
    ReadEventFile(path);
    FAIL() << "a corrupt record was accepted";
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("record 1"), std::string::npos) << err.what();
  }
  fs::remove_all(dir);
}

TEST(TbEvents, RunLogWritesMetricsAndEvalRowsAsScalars) {
  // GIVEN a run directory with logging.tensorboard on (the default)
  const fs::path dir = FreshDir("runlog");
  proto::Config c;
  c.mutable_logging()->set_run_dir(dir.string());
  c.mutable_logging()->set_run_name("r");
  c.mutable_logging()->set_quiet(true);
  {
    RunLog log(c, "");
    // WHEN an update's metrics and an evaluation are logged
    log.Metrics({{"env_steps", 640}, {"charts/success_rate", 0.75}});
    EvalSummary s;
    s.success_rate = 0.5;
    log.Eval(640, s);
  }
  // THEN one event file holds both, at x = env_steps, eval columns under eval/
  const std::vector<fs::path> files = EventFiles(dir / "r");
  ASSERT_EQ(files.size(), 1u);
  const std::vector<tensorboard::Event> e = ReadEventFile(files[0].string());
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[1].step(), 640);
  EXPECT_EQ(e[1].summary().value(0).tag(), "charts/success_rate");
  EXPECT_FLOAT_EQ(e[1].summary().value(0).simple_value(), 0.75f);
  EXPECT_EQ(e[2].step(), 640);
  EXPECT_EQ(e[2].summary().value(0).tag(), "eval/success_rate");
  EXPECT_FLOAT_EQ(e[2].summary().value(0).simple_value(), 0.5f);
  fs::remove_all(dir);
}

TEST(TbEvents, OffWritesNoEventFile) {
  const fs::path dir = FreshDir("off");
  proto::Config c;
  c.mutable_logging()->set_run_dir(dir.string());
  c.mutable_logging()->set_run_name("r");
  c.mutable_logging()->set_tensorboard(false);
  { RunLog log(c, ""); }
  EXPECT_TRUE(EventFiles(dir / "r").empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uavloc
