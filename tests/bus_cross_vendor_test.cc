// A Fast DDS participant and a Cyclone DDS participant on one domain, in one
// process, interoperate on the wire (DESIGN §4): the same IDL, @final structs
// (XCDR1), no type objects. Matching across vendors takes about a second.
#include <gtest/gtest.h>

#include "common/bus/bus.h"
#include "tests/bus_test_util.h"

namespace uavloc::bus {
namespace {

class BusCrossVendor : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!VendorAvailable(proto::FASTDDS) || !VendorAvailable(proto::CYCLONEDDS))
      GTEST_SKIP() << "built without DDS";
    const int domain = testing::FreshDomain();
    fast_ = MakeBus(proto::FASTDDS, domain, "fast");
    cyclone_ = MakeBus(proto::CYCLONEDDS, domain, "cyclone");
  }
  std::unique_ptr<Bus> fast_, cyclone_;
};

TEST_F(BusCrossVendor, LockStepTopicsBothWays) {
  // GIVEN a Fast DDS world and a Cyclone DDS agent
  auto obs_w = fast_->Writer<ObservationMsg>(Topic::kObservation);
  auto obs_r = cyclone_->Reader<ObservationMsg>(Topic::kObservation);
  auto act_w = cyclone_->Writer<ActionMsg>(Topic::kAction);
  auto act_r = fast_->Reader<ActionMsg>(Topic::kAction);
  auto map_w = cyclone_->Writer<MapDeltaMsg>(Topic::kMapDelta);
  auto map_r = fast_->Reader<MapDeltaMsg>(Topic::kMapDelta);
  for (Endpoint* e : std::initializer_list<Endpoint*>{obs_w.get(), obs_r.get(), act_w.get(),
                                                      act_r.get(), map_w.get(), map_r.get()})
    ASSERT_TRUE(e->WaitForMatched(1, Millis(8000))) << e->spec().name;
  constexpr int64_t kProbe = 1000;  // a probe per topic until each reader hears its writer
  ASSERT_TRUE(testing::PrimeUntilHeard(obs_w.get(), obs_r.get(),
                                       testing::Observation(2, 1, kProbe, 64)));
  ASSERT_TRUE(testing::PrimeUntilHeard(act_w.get(), act_r.get(), testing::Action(2, 1, kProbe, 64)));
  ASSERT_TRUE(testing::PrimeUntilHeard(map_w.get(), map_r.get(), testing::MapDeltas(2, 1, kProbe)));
  // WHEN observations go Fast -> Cyclone and actions, map deltas Cyclone -> Fast
  for (int t = 0; t < 3; ++t) {
    ASSERT_TRUE(obs_w->Write(testing::Observation(2, 1, t, 64)));
    ASSERT_TRUE(act_w->Write(testing::Action(2, 1, t, 64)));
  }
  ASSERT_TRUE(map_w->Write(testing::MapDeltas(2, 1, 0)));
  // THEN each side reads exactly what the other wrote, in order
  std::vector<ObservationMsg> obs;
  std::vector<ActionMsg> act;
  std::vector<MapDeltaMsg> map;
  auto take = [&](auto* r, size_t n, auto* all) {
    while (all->size() < n && testing::TakeAtLeast(r, all->size() + 1, all))
      testing::DropTick(all, kProbe);
    return all->size() >= n;
  };
  ASSERT_TRUE(take(obs_r.get(), 3, &obs));
  ASSERT_TRUE(take(act_r.get(), 3, &act));
  ASSERT_TRUE(take(map_r.get(), 1, &map));
  for (int t = 0; t < 3; ++t) {
    const ObservationMsg want = testing::Observation(2, 1, t, 64);
    EXPECT_EQ(obs[size_t(t)].tick, t);
    EXPECT_EQ(obs[size_t(t)].drone_id, 1);
    ASSERT_EQ(obs[size_t(t)].reading.size(), 64u);
    EXPECT_EQ(obs[size_t(t)].reading[63].signal, want.reading[63].signal);
    EXPECT_EQ(obs[size_t(t)].reading[63].position, want.reading[63].position);
    EXPECT_EQ(obs[size_t(t)].reading[63].heard, want.reading[63].heard);  // env.links
    EXPECT_TRUE(obs[size_t(t)].reading[1].success);
    ASSERT_EQ(obs[size_t(t)].reset.size(), 1u);
    EXPECT_EQ(obs[size_t(t)].reset[0].reading.episode, 8);
    ASSERT_EQ(obs[size_t(t)].plan.size(), 1u);  // env.floor_plan
    EXPECT_EQ(obs[size_t(t)].plan[0].env, 1);
    EXPECT_EQ(obs[size_t(t)].plan[0].walls, want.plan[0].walls);
    EXPECT_EQ(act[size_t(t)].actions, testing::Action(2, 1, t, 64).actions);
  }
  const MapDeltaMsg want = testing::MapDeltas(2, 1, 0);
  ASSERT_EQ(map[0].env.size(), 2u);
  EXPECT_EQ(map[0].env[1].env, 3);
  EXPECT_EQ(map[0].env[1].delta.drone, 1);
  EXPECT_EQ(map[0].env[1].delta.visits, want.env[1].delta.visits);
  EXPECT_EQ(map[0].env[1].delta.obstacle, want.env[1].delta.obstacle);
  EXPECT_EQ(map[0].env[1].delta.position, want.env[1].delta.position);
  EXPECT_EQ(map[0].env[1].delta.step, want.env[1].delta.step);
  EXPECT_EQ(map[0].env[1].delta.signal_sum, want.env[1].delta.signal_sum);
  EXPECT_TRUE(map[0].env[0].delta.signal_sum.empty());
  ASSERT_EQ(map[0].env[1].delta.relay.size(), 1u);  // env.links.relay
  EXPECT_EQ(map[0].env[1].delta.relay[0].origin, want.env[1].delta.relay[0].origin);
  EXPECT_EQ(map[0].env[1].delta.relay[0].cells, 1);
  EXPECT_EQ(map[0].env[1].delta.relay[0].obstacles, 1);
  EXPECT_EQ(map[0].env[1].delta.relay[0].position, 6);
  EXPECT_EQ(map[0].env[1].delta.relay[0].step, 10);
  EXPECT_TRUE(map[0].env[0].delta.relay.empty());
}

// A late joiner of one vendor receives the 1.2 MB policy a trainer of the other
// vendor published before it joined. (One direction at a time: the topic is
// keyless, so a depth-1 reader keeps one sample across all writers.)
void ExpectLateJoinerGetsWeights(Bus* trainer, Bus* agent, int64_t version) {
  // GIVEN a trainer that published a policy before anyone listened
  auto w = trainer->Writer<PolicyWeightsMsg>(Topic::kWeights);
  ASSERT_TRUE(w->Write(testing::Weights(version, 300000)));
  // WHEN an agent of the other vendor subscribes
  auto r = agent->Reader<PolicyWeightsMsg>(Topic::kWeights);
  // THEN it receives that policy, intact
  std::vector<PolicyWeightsMsg> got;
  ASSERT_TRUE(testing::TakeAtLeast(r.get(), 1, &got));
  EXPECT_EQ(got[0].version, version);
  EXPECT_TRUE(got[0].params == testing::Weights(version, 300000).params);
}

TEST_F(BusCrossVendor, LateJoinerGetsLargeWeightsFastToCyclone) {
  ExpectLateJoinerGetsWeights(fast_.get(), cyclone_.get(), 5);
}

TEST_F(BusCrossVendor, LateJoinerGetsLargeWeightsCycloneToFast) {
  ExpectLateJoinerGetsWeights(cyclone_.get(), fast_.get(), 6);
}

TEST_F(BusCrossVendor, InvalidSamplesFromTheOtherVendorAreDropped) {
  // GIVEN a Cyclone writer and a Fast DDS reader of actions
  auto w = cyclone_->Writer<ActionMsg>(Topic::kAction);
  auto r = fast_->Reader<ActionMsg>(Topic::kAction);
  ASSERT_TRUE(w->WaitForMatched(1, Millis(8000)));
  ASSERT_TRUE(r->WaitForMatched(1, Millis(8000)));
  // WHEN an action index 200 is sent unchecked between two good actions
  ActionMsg bad = testing::Action(0, 0, 1, 4);
  bad.actions[2] = 200;
  ASSERT_TRUE(w->Write(testing::Action(0, 0, 0, 4)));
  ASSERT_TRUE(w->WriteUnchecked(bad));
  ASSERT_TRUE(w->Write(testing::Action(0, 0, 2, 4)));
  // THEN the reader passes on the two good ones and counts one drop
  std::vector<ActionMsg> got;
  ASSERT_TRUE(testing::TakeAtLeast(r.get(), 2, &got));
  EXPECT_EQ(got[0].tick, 0);
  EXPECT_EQ(got[1].tick, 2);
  EXPECT_EQ(r->dropped(), 1);
}

}  // namespace
}  // namespace uavloc::bus
