// Per-drone partitions (common/bus/partition.h, docs/security.md): the pure
// key check, then both DDS backends end to end — a writer in drone 1's
// partition is heard, its samples keyed drone 1 are taken and those keyed
// drone 0 dropped; MatchedIn counts writers per partition; a writer in the
// default partition (the test tools') still matches.
#include <gtest/gtest.h>

#include "common/bus/bus.h"
#include "tests/bus_test_util.h"

namespace uavloc::bus {
namespace {

ActionMsg Action(int world, int drone, int64_t tick) {
  ActionMsg a;
  a.world_id = world, a.drone_id = drone, a.tick = tick;
  a.actions.assign(4, 1);
  return a;
}

TEST(BusPartition, KeyMustBeTheWritersPartition) {
  const std::vector<std::string> own = {"w0.d1"}, any = {"*"}, none = {};
  std::string why;
  // GIVEN samples keyed world 0 drone 1 / drone 0 THEN only drone 1's pass from w0.d1
  EXPECT_TRUE(KeyMatchesPartition(Action(0, 1, 0), own, true, &why));
  EXPECT_FALSE(KeyMatchesPartition(Action(0, 0, 0), own, true, &why));
  EXPECT_EQ(why, "key world 0 drone 0 from a writer in partition 'w0.d1' (allowed: only 'w0.d0')");
  // AND a writer in the pattern "*" speaks for nobody
  EXPECT_FALSE(KeyMatchesPartition(Action(0, 1, 0), any, false, &why));
  // AND the default partition passes only where partitions are not required
  EXPECT_TRUE(KeyMatchesPartition(Action(0, 0, 0), none, false, &why));
  EXPECT_FALSE(KeyMatchesPartition(Action(0, 0, 0), none, true, &why));
  EXPECT_EQ(why, "key world 0 drone 0 from a writer in the default partition (allowed: only 'w0.d0')");
  // AND a gradient's agent_id must be its (world, drone)'s
  GradientMsg g;
  g.world_id = 0, g.drone_id = 1, g.agent_id = 1;
  EXPECT_TRUE(KeyMatchesPartition(g, own, true, &why));
  g.agent_id = 0;
  EXPECT_FALSE(KeyMatchesPartition(g, own, true, &why));
  // AND other kinds are not per drone
  EXPECT_TRUE(KeyMatchesPartition(testing::Observation(0, 0, 0, 4), own, true, &why));
  EXPECT_EQ(DronePartition(3, 12), "w3.d12");
}

class BusPartitionDds : public ::testing::TestWithParam<proto::Vendor> {
 protected:
  void SetUp() override {
    if (!VendorAvailable(GetParam())) GTEST_SKIP() << VendorName(GetParam()) << " not compiled in";
    domain_ = testing::FreshDomain();
  }
  int domain_ = 0;
};

TEST_P(BusPartitionDds, DropsSamplesKeyedForAnotherDrone) {
  // GIVEN drone 1's writer in its partition, a tool's writer in the default one, a world's reader
  auto agent = MakeBus(GetParam(), domain_, "agent0.1");
  auto tool = MakeBus(GetParam(), domain_, "tool");
  auto world = MakeBus(GetParam(), domain_, "world0");
  auto w = agent->Writer<ActionMsg>(Topic::kAction, DronePartition(0, 1));
  auto t = tool->Writer<ActionMsg>(Topic::kAction);
  auto r = world->Reader<ActionMsg>(Topic::kAction);
  ASSERT_TRUE(r->WaitForMatched(2, Millis(8000)));
  ASSERT_TRUE(w->WaitForMatched(1, Millis(8000)));
  ASSERT_TRUE(t->WaitForMatched(1, Millis(8000)));
  // THEN the reader counts one matched writer per partition
  EXPECT_EQ(r->MatchedIn("w0.d1"), 1);
  EXPECT_EQ(r->MatchedIn("w0.d0"), 0);
  // WHEN drone 1's writer sends its own key and drone 0's, the tool drone 0's
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(w->Write(Action(0, 0, k)));  // not its drone: dropped
    ASSERT_TRUE(w->Write(Action(0, 1, k)));
  }
  ASSERT_TRUE(t->Write(Action(0, 0, 99)));  // default partition, insecure: heard
  // THEN the world takes drone 1's five and the tool's one, and drops five
  std::vector<ActionMsg> got;
  ASSERT_TRUE(testing::TakeAtLeast(r.get(), 6, &got));
  int drone1 = 0, tool_samples = 0;
  for (const ActionMsg& a : got) {
    if (a.drone_id == 1) ++drone1;
    if (a.tick == 99) ++tool_samples;
    EXPECT_TRUE(a.drone_id == 1 || a.tick == 99) << "drone " << a.drone_id << " tick " << a.tick;
  }
  EXPECT_EQ(drone1, 5);
  EXPECT_EQ(tool_samples, 1);
  EXPECT_EQ(r->dropped(), 5);
}

INSTANTIATE_TEST_SUITE_P(Vendors, BusPartitionDds,
                         ::testing::Values(proto::FASTDDS, proto::CYCLONEDDS),
                         [](const auto& info) { return std::string(VendorName(info.param)); });

}  // namespace
}  // namespace uavloc::bus
