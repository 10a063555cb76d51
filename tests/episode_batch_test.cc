// EpisodeBatch (common/node/node_runtime.h): the finished episodes of a world
// or agent leave as one EpisodeStats sample when due (a rollout's end), or at
// once when the batch is full — never as a sample per episode, never empty.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/bus/bus.h"
#include "common/node/node_runtime.h"
#include "tests/bus_test_util.h"

namespace uavloc::node {
namespace {

using bus::EpisodeRecord;
using bus::EpisodeStatsMsg;
using bus::Millis;

class EpisodeBatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = bus::testing::FreshDomain();
    sender_ = bus::MakeBus(proto::INPROC, domain_, "world");
    receiver_ = bus::MakeBus(proto::INPROC, domain_, "trainer");
    w_ = sender_->Writer<EpisodeStatsMsg>(bus::Topic::kEpisodeStats);
    r_ = receiver_->Reader<EpisodeStatsMsg>(bus::Topic::kEpisodeStats);
    ASSERT_TRUE(w_->WaitForMatched(1, Millis(2000)));
  }
  // Every sample that arrived so far (the in-process bus delivers at once).
  std::vector<EpisodeStatsMsg> Arrived() {
    std::vector<EpisodeStatsMsg> got;
    r_->Take(&got, 64);
    return got;
  }
  static EpisodeRecord Record(int env) { return {env, 100 + env, env % 2 == 0, 7, 0, 1.5f}; }

  int domain_ = 0;
  std::unique_ptr<bus::Bus> sender_, receiver_;
  std::unique_ptr<bus::TopicWriter<EpisodeStatsMsg>> w_;
  std::unique_ptr<bus::TopicReader<EpisodeStatsMsg>> r_;
};

TEST_F(EpisodeBatchTest, HoldsEpisodesUntilDueThenSendsThemAsOneSample) {
  // GIVEN a world's batch with three finished episodes
  EpisodeBatch batch(3, -1);
  for (int e = 0; e < 3; ++e) batch.Add(Record(e));
  // WHEN it is not due THEN nothing leaves
  batch.SendIf(false, *w_);
  EXPECT_TRUE(Arrived().empty());
  // WHEN it is due THEN one sample carries all three, in order, and the batch is empty
  batch.SendIf(true, *w_);
  const std::vector<EpisodeStatsMsg> got = Arrived();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].world_id, 3);
  EXPECT_EQ(got[0].drone_id, -1);
  ASSERT_EQ(got[0].episodes.size(), 3u);
  for (int e = 0; e < 3; ++e) EXPECT_EQ(got[0].episodes[size_t(e)].episode, 100 + e);
  batch.SendIf(true, *w_);
  EXPECT_TRUE(Arrived().empty()) << "an empty batch sent a sample";
}

TEST_F(EpisodeBatchTest, AFullBatchLeavesBeforeItIsDueAndStaysValid) {
  // GIVEN an agent's batch that reaches kMaxEnvs records within one rollout
  EpisodeBatch batch(0, 1);
  for (int k = 0; k < bus::kMaxEnvs - 1; ++k) batch.Add(Record(k));
  batch.SendIf(false, *w_);
  EXPECT_TRUE(Arrived().empty());
  // WHEN one more tick ends episodes THEN the batch leaves at once, within the wire's limit
  for (int e = 0; e < 5; ++e) batch.Add(Record(e));
  batch.SendIf(false, *w_);
  const std::vector<EpisodeStatsMsg> got = Arrived();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].episodes.size(), size_t(bus::kMaxEnvs) + 4);
  std::string why;
  EXPECT_TRUE(bus::Validate(got[0], &why)) << why;
}

}  // namespace
}  // namespace uavloc::node
