// Garbled bytes on the wire (not just out-of-range values): a raw Fast DDS
// writer publishes payloads no serializer would produce under the real type
// names. Readers of both vendors must neither crash nor stall, must drop what
// decodes to an invalid message, and must still deliver the good samples.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <thread>

#include "common/bus/bus.h"
#include "common/bus/raw_writer.h"
#include "tests/bus_test_util.h"

namespace uavloc::bus {
namespace {

template <class V>
void Put(std::vector<uint8_t>* b, size_t offset, V v) {
  if (b->size() < offset + sizeof(V)) b->resize(offset + sizeof(V));
  std::memcpy(b->data() + offset, &v, sizeof(V));
}

// XCDR1 little-endian body of an EpisodeStats with one EpisodeRecord (@final:
// plain CDR, aligned relative to the end of the encapsulation header).
std::vector<uint8_t> EpisodeStatsBody(int32_t env, int64_t episode, uint8_t success) {
  std::vector<uint8_t> b(40, 0);
  Put<int32_t>(&b, 0, 1);         // world_id
  Put<int32_t>(&b, 4, -1);        // drone_id
  Put<uint32_t>(&b, 8, 1);        // episodes: length 1
  Put<int32_t>(&b, 12, env);      // episodes[0].env
  Put<int64_t>(&b, 16, episode);  // .episode (8-aligned)
  b[24] = success;                // .success (boolean)
  Put<int32_t>(&b, 28, 17);       // .steps
  Put<int32_t>(&b, 32, 0);        // .crashes
  Put<float>(&b, 36, 12.5f);      // .episode_return
  return b;
}

class BusHostile : public ::testing::TestWithParam<proto::Vendor> {
 protected:
  void SetUp() override {
    if (!VendorAvailable(proto::FASTDDS)) GTEST_SKIP() << "built without DDS";
    domain_ = testing::FreshDomain();
  }
  int domain_ = 0;
};

TEST_P(BusHostile, GarbledEpisodeStatsNeverReachTheNode) {
  // GIVEN a reader of the tested vendor and a raw writer
  auto bus = MakeBus(GetParam(), domain_, "trainer");
  auto r = bus->Reader<EpisodeStatsMsg>(Topic::kEpisodeStats);
  auto raw = MakeRawWriterForTest(domain_, Topic::kEpisodeStats);
  ASSERT_TRUE(raw->WaitForMatched(1, Millis(8000)));
  ASSERT_TRUE(r->WaitForMatched(1, Millis(8000)));
  std::mt19937 rng(7);
  std::vector<uint8_t> noise(1000);
  for (uint8_t& x : noise) x = uint8_t(rng());
  std::vector<uint8_t> truncated = EpisodeStatsBody(0, 1, 1);
  truncated.resize(10);
  // WHEN garbage is interleaved with good samples (episode 100 + i)
  const std::vector<std::vector<uint8_t>> garbage = {
      {},
      truncated,
      EpisodeStatsBody(0, 1, 7) /* boolean 7 */,
      noise,
      EpisodeStatsBody(-5, 1, 1) /* decodes, but env < 0 */};
  int good = 0;
  for (const auto& g : garbage) {
    ASSERT_TRUE(raw->Write(g));
    ASSERT_TRUE(raw->Write(EpisodeStatsBody(good, 100 + good, 1)));
    ++good;
  }
  // THEN exactly the good samples arrive, intact, and the reader does not stall
  std::vector<EpisodeStatsMsg> got;
  ASSERT_TRUE(testing::TakeAtLeast(r.get(), size_t(good), &got));
  std::this_thread::sleep_for(Millis(100));
  std::vector<EpisodeStatsMsg> more;
  r->Take(&more, 64);
  got.insert(got.end(), more.begin(), more.end());
  ASSERT_EQ(got.size(), size_t(good));
  for (int i = 0; i < good; ++i) {
    ASSERT_EQ(got[size_t(i)].episodes.size(), 1u);
    const EpisodeRecord& e = got[size_t(i)].episodes[0];
    EXPECT_EQ(e.env, i);
    EXPECT_EQ(e.episode, 100 + i);
    EXPECT_TRUE(e.success);
    EXPECT_EQ(e.steps, 17);
    EXPECT_EQ(e.episode_return, 12.5f);
  }
  EXPECT_GE(r->dropped(), 1);  // the one that decodes
  EXPECT_FALSE(r->HasData());  // nothing undeliverable is left behind
}

TEST_P(BusHostile, HugeSequenceLengthIsRejectedWithoutAllocating) {
  // GIVEN a weights reader and a raw writer
  auto bus = MakeBus(GetParam(), domain_, "agent");
  auto r = bus->Reader<PolicyWeightsMsg>(Topic::kWeights);
  auto raw = MakeRawWriterForTest(domain_, Topic::kWeights);
  ASSERT_TRUE(raw->WaitForMatched(1, Millis(8000)));
  // WHEN a weights sample claims 4 billion floats but carries two, then a good one follows
  std::vector<uint8_t> b(44, 0);
  Put<int64_t>(&b, 0, 9);              // version
  Put<uint32_t>(&b, 32, 0xFFFFFFF0u);  // params length (after version, round, env_steps, incarnation)
  ASSERT_TRUE(raw->Write(b));
  std::this_thread::sleep_for(Millis(50));
  std::vector<uint8_t> ok(48, 0);
  Put<int64_t>(&ok, 0, 10);
  Put<uint32_t>(&ok, 32, 3);
  Put<float>(&ok, 36, 1.f), Put<float>(&ok, 40, 2.f), Put<float>(&ok, 44, 3.f);
  ASSERT_TRUE(raw->Write(ok));
  // THEN the reader survives and delivers only the good one
  std::vector<PolicyWeightsMsg> got;
  ASSERT_TRUE(testing::TakeAtLeast(r.get(), 1, &got));
  EXPECT_EQ(got.back().version, 10);
  EXPECT_EQ(got.back().params, (std::vector<float>{1.f, 2.f, 3.f}));
}

INSTANTIATE_TEST_SUITE_P(Readers, BusHostile, ::testing::Values(proto::FASTDDS, proto::CYCLONEDDS),
                         [](const auto& info) { return std::string(VendorName(info.param)); });

}  // namespace
}  // namespace uavloc::bus
