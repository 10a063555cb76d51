// One conformance suite for the three bus backends (INPROC, FASTDDS,
// CYCLONEDDS): every backend must pass the same specification. Each test uses
// its own DDS domain (FreshDomain) so parallel ctest processes do not cross-talk.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "common/bus/bus.h"
#include "tests/bus_test_util.h"

namespace uavloc::bus {
namespace {

using testing::FreshDomain;

class BusConformance : public ::testing::TestWithParam<proto::Vendor> {
 protected:
  void SetUp() override {
    if (!VendorAvailable(GetParam())) GTEST_SKIP() << VendorName(GetParam()) << " not compiled in";
    domain_ = FreshDomain();
  }
  std::unique_ptr<Bus> NewBus(const std::string& name) {
    return MakeBus(GetParam(), domain_, name);
  }
  int domain_ = 0;
};

TEST_P(BusConformance, DeliversEverySampleInOrderPerWriter) {
  // GIVEN two worlds' writers (one per bus, one drone each) and one reader
  auto a = NewBus("world0"), b = NewBus("world1"), c = NewBus("agent");
  auto wa = a->Writer<ObservationMsg>(Topic::kObservation);
  auto wb = b->Writer<ObservationMsg>(Topic::kObservation);
  auto r = c->Reader<ObservationMsg>(Topic::kObservation);
  ASSERT_TRUE(wa->WaitForMatched(1, Millis(8000)));
  ASSERT_TRUE(wb->WaitForMatched(1, Millis(8000)));
  ASSERT_TRUE(r->WaitForMatched(2, Millis(8000)));
  // WHEN each writes 10 observations (fewer than the keep-last depth)
  for (int t = 0; t < 10; ++t) {
    ASSERT_TRUE(wa->Write(testing::Observation(0, 0, t, 4)));
    ASSERT_TRUE(wb->Write(testing::Observation(1, 0, t, 4)));
  }
  // THEN all 20 arrive, each writer's in write order, contents intact
  std::vector<ObservationMsg> got;
  ASSERT_TRUE(testing::TakeAtLeast(r.get(), 20, &got));
  EXPECT_EQ(got.size(), 20u);
  int64_t next[2] = {0, 0};
  for (const ObservationMsg& m : got) {
    ASSERT_TRUE(m.world_id == 0 || m.world_id == 1);
    EXPECT_EQ(m.tick, next[m.world_id]++) << "world " << m.world_id;
    const ObservationMsg want = testing::Observation(m.world_id, 0, m.tick, 4);
    ASSERT_EQ(m.reading.size(), want.reading.size());
    EXPECT_EQ(m.reading[3].signal, want.reading[3].signal);
    EXPECT_EQ(m.reading[2].obstacle, want.reading[2].obstacle);
    ASSERT_EQ(m.reset.size(), 1u);
    EXPECT_EQ(m.reset[0].env, 1);
    EXPECT_EQ(m.reset[0].reading.episode, 8);
    ASSERT_EQ(m.plan.size(), 1u);  // env.floor_plan: the walls of env 1's next episode
    EXPECT_EQ(m.plan[0].env, 1);
    EXPECT_EQ(m.plan[0].walls, want.plan[0].walls);
  }
  EXPECT_EQ(r->dropped(), 0);
}

// A sample of T through a fresh writer and reader of `topic` (written three
// times: the heartbeat topic is best-effort).
template <class T>
T RoundTrip(Bus* from, Bus* to, Topic topic, const T& msg) {
  auto w = from->Writer<T>(topic);
  auto r = to->Reader<T>(topic);
  EXPECT_TRUE(w->WaitForMatched(1, Millis(8000)));
  EXPECT_TRUE(r->WaitForMatched(1, Millis(8000)));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(w->Write(msg));
  std::vector<T> got;
  EXPECT_TRUE(testing::TakeAtLeast(r.get(), 1, &got));
  return got.empty() ? T{} : got.back();
}

TEST_P(BusConformance, CarriesIncarnations) {
  // GIVEN messages stamped with their sender's incarnation (crash-recovery)
  auto a = NewBus("sender"), b = NewBus("receiver");
  ObservationMsg obs = testing::Observation(0, 0, 3, 2);
  obs.incarnation = 1797000000000001;
  MapDeltaMsg delta = testing::MapDeltas(0, 1, 3);
  delta.incarnation = 1797000000000002;
  PolicyWeightsMsg weights = testing::Weights(4, 10);
  weights.incarnation = 1797000000000003;
  GradientMsg grad;
  grad.samples = 1;
  grad.grad.assign(10, 0.25f);
  grad.trainer_incarnation = 1797000000000004;
  MemberMsg member;
  member.incarnation = 1797000000000005;
  // WHEN each crosses the bus THEN the incarnation arrives unchanged
  EXPECT_EQ(RoundTrip(a.get(), b.get(), Topic::kObservation, obs).incarnation, obs.incarnation);
  EXPECT_EQ(RoundTrip(a.get(), b.get(), Topic::kMapDelta, delta).incarnation, delta.incarnation);
  EXPECT_EQ(RoundTrip(a.get(), b.get(), Topic::kWeights, weights).incarnation,
            weights.incarnation);
  EXPECT_EQ(RoundTrip(a.get(), b.get(), Topic::kGradient, grad).trainer_incarnation,
            grad.trainer_incarnation);
  EXPECT_EQ(RoundTrip(a.get(), b.get(), Topic::kMember, member).incarnation, member.incarnation);
}

TEST_P(BusConformance, CarriesEpisodeBatchesWhole) {
  // GIVEN a batch of three finished episodes (EpisodeStats, one sample per rollout)
  auto a = NewBus("world"), b = NewBus("trainer");
  EpisodeStatsMsg m;
  m.world_id = 5;
  m.drone_id = 2;
  for (int k = 0; k < 3; ++k)
    m.episodes.push_back({10 + k, 1000 + k, k == 1, 40 + k, k, -2.5f * float(k)});
  // WHEN it crosses the bus THEN every record arrives, in order, every field intact
  const EpisodeStatsMsg got = RoundTrip(a.get(), b.get(), Topic::kEpisodeStats, m);
  EXPECT_EQ(got.world_id, 5);
  EXPECT_EQ(got.drone_id, 2);
  ASSERT_EQ(got.episodes.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const EpisodeRecord& e = got.episodes[size_t(k)];
    EXPECT_EQ(e.env, 10 + k);
    EXPECT_EQ(e.episode, 1000 + k);
    EXPECT_EQ(e.success, k == 1);
    EXPECT_EQ(e.steps, 40 + k);
    EXPECT_EQ(e.crashes, k);
    EXPECT_EQ(e.episode_return, -2.5f * float(k));
  }
}

TEST_P(BusConformance, CarriesTwoMegabyteSamples) {
  // GIVEN a gradient writer and reader (reliable, ~1.2 MB in production)
  auto a = NewBus("agent"), b = NewBus("trainer");
  auto w = a->Writer<GradientMsg>(Topic::kGradient);
  auto r = b->Reader<GradientMsg>(Topic::kGradient);
  ASSERT_TRUE(w->WaitForMatched(1, Millis(8000)));
  ASSERT_TRUE(r->WaitForMatched(1, Millis(8000)));
  // WHEN three 2 MB gradients are written
  GradientMsg g;
  g.agent_id = 3;
  g.samples = 128;
  g.grad.resize(512 * 1024);
  for (int k = 0; k < 3; ++k) {
    g.round = k;
    for (size_t i = 0; i < g.grad.size(); ++i) g.grad[i] = float(k) + float(i % 4093) * 1e-4f;
    ASSERT_TRUE(w->Write(g));
  }
  // THEN all three arrive in order, bit-identical
  std::vector<GradientMsg> got;
  ASSERT_TRUE(testing::TakeAtLeast(r.get(), 3, &got));
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(got[size_t(k)].round, k);
    g.round = k;
    for (size_t i = 0; i < g.grad.size(); ++i) g.grad[i] = float(k) + float(i % 4093) * 1e-4f;
    EXPECT_TRUE(got[size_t(k)].grad == g.grad) << "round " << k;
  }
}

TEST_P(BusConformance, KeepsKeyedInstancesApart) {
  // GIVEN one writer carrying two drones' observations (keys differ by drone_id)
  auto a = NewBus("world"), b = NewBus("agent");
  auto w = a->Writer<ObservationMsg>(Topic::kObservation);
  auto r = b->Reader<ObservationMsg>(Topic::kObservation);
  ASSERT_TRUE(w->WaitForMatched(1, Millis(8000)));
  ASSERT_TRUE(r->WaitForMatched(1, Millis(8000)));
  // WHEN drone 1 writes once and then drone 0 floods past the keep-last depth
  const int depth = Spec(Topic::kObservation).qos.depth;
  ASSERT_TRUE(w->Write(testing::Observation(0, 1, 0, 2)));
  for (int t = 0; t < depth + 4; ++t) ASSERT_TRUE(w->Write(testing::Observation(0, 0, t, 2)));
  // THEN drone 1's sample survives (depth is per instance), drone 0's arrive in
  // order up to the last, and no sample carries the other drone's readings
  std::vector<ObservationMsg> got;
  const auto deadline = std::chrono::steady_clock::now() + Millis(8000);
  std::vector<ObservationMsg> chunk;
  // (DDS may hand out samples grouped by instance, so look at all of them.)
  auto last_seen = [&] {
    for (const ObservationMsg& m : got)
      if (m.drone_id == 0 && m.tick == depth + 3) return true;
    return false;
  };
  while (!last_seen() && std::chrono::steady_clock::now() < deadline) {
    if (!r->WaitAny(Millis(200))) continue;
    r->Take(&chunk, 64);
    got.insert(got.end(), chunk.begin(), chunk.end());
  }
  int drone1 = 0, drone0 = 0;
  int64_t prev = -1;
  for (const ObservationMsg& m : got) {
    EXPECT_FLOAT_EQ(m.reading[0].signal, float(m.drone_id) * 0.1f);
    if (m.drone_id == 1) ++drone1;
    if (m.drone_id == 0) {
      ++drone0;
      EXPECT_GT(m.tick, prev);
      prev = m.tick;
    }
  }
  EXPECT_EQ(drone1, 1);
  EXPECT_EQ(prev, depth + 3);
  EXPECT_LE(drone0, depth + 4);
  if (GetParam() == proto::INPROC) {
    EXPECT_EQ(drone0, depth);  // synchronous delivery: the oldest 4 were overwritten
  }
}

TEST_P(BusConformance, LateJoinerReceivesLatestWeights) {
  // GIVEN a trainer that published three 1.2 MB policies before any agent joined
  auto trainer = NewBus("trainer");
  auto w = trainer->Writer<PolicyWeightsMsg>(Topic::kWeights);
  for (int v = 1; v <= 3; ++v) ASSERT_TRUE(w->Write(testing::Weights(v, 300000)));
  // WHEN an agent subscribes afterwards
  auto agent = NewBus("agent");
  auto r = agent->Reader<PolicyWeightsMsg>(Topic::kWeights);
  // THEN it receives exactly the latest one (TRANSIENT_LOCAL, depth 1)
  std::vector<PolicyWeightsMsg> got;
  ASSERT_TRUE(testing::TakeAtLeast(r.get(), 1, &got));
  std::this_thread::sleep_for(Millis(100));  // nothing older may trickle in
  std::vector<PolicyWeightsMsg> more;
  r->Take(&more, 8);
  EXPECT_TRUE(more.empty());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].version, 3);
  EXPECT_TRUE(got[0].params == testing::Weights(3, 300000).params);
}

TEST_P(BusConformance, DropsAndCountsInvalidSamples) {
  struct Case {
    const char* name;
    void (*spoil)(ObservationMsg*);
  };
  const Case cases[] = {
      {"NaN signal", [](ObservationMsg* m) { m->reading[0].signal = std::nanf(""); }},
      {"no readings", [](ObservationMsg* m) { m->reading.clear(); }},
      {"reset of an env that is not done", [](ObservationMsg* m) { m->reset[0].env = 0; }},
      {"missing reset", [](ObservationMsg* m) { m->reset.clear(); }},
      {"plan of the wrong size", [](ObservationMsg* m) { m->plan[0].walls.resize(3); }},
      {"drone id out of range", [](ObservationMsg* m) { m->drone_id = 9999; }},
      {"position off the map", [](ObservationMsg* m) { m->reading[2].position.row = 25; }},
      {"obstacle flag 7", [](ObservationMsg* m) { m->reading[0].obstacle[3] = 7; }},
  };
  // GIVEN a matched writer and reader
  auto a = NewBus("hostile"), b = NewBus("agent");
  auto w = a->Writer<ObservationMsg>(Topic::kObservation);
  auto r = b->Reader<ObservationMsg>(Topic::kObservation);
  ASSERT_TRUE(w->WaitForMatched(1, Millis(8000)));
  ASSERT_TRUE(r->WaitForMatched(1, Millis(8000)));
  const int64_t before = InvalidCount(MsgKind::kObservation);
  // WHEN each bad sample is sent unchecked between good ones (ticks count the good ones)
  int64_t tick = 0;
  ASSERT_TRUE(w->Write(testing::Observation(0, 0, tick++, 3)));
  for (const Case& c : cases) {
    ObservationMsg bad = testing::Observation(0, 0, 100, 3);
    c.spoil(&bad);
    EXPECT_FALSE(w->Write(bad)) << c.name << ": Write() must refuse it";
    ASSERT_TRUE(w->WriteUnchecked(bad)) << c.name;
    ASSERT_TRUE(w->Write(testing::Observation(0, 0, tick++, 3)));
  }
  // THEN the reader sees exactly the good ones, in order, and counts the rest
  std::vector<ObservationMsg> got;
  ASSERT_TRUE(testing::TakeAtLeast(r.get(), size_t(tick), &got));
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].tick, int64_t(i));
  const int64_t bad = int64_t(std::size(cases));
  const auto deadline = std::chrono::steady_clock::now() + Millis(2000);
  while (r->dropped() < bad && std::chrono::steady_clock::now() < deadline) r->Take(&got, 64);
  EXPECT_EQ(r->dropped(), bad);
  EXPECT_EQ(InvalidCount(MsgKind::kObservation) - before, bad);
  EXPECT_EQ(w->rejected(), bad);
}

TEST_P(BusConformance, WakeUnblocksEveryWait) {
  // GIVEN a reader waiting for data and a writer waiting for readers that never come
  auto bus = NewBus("node");
  auto r = bus->Reader<ControlMsg>(Topic::kControl);
  auto w = bus->Writer<GradientMsg>(Topic::kGradient);
  std::atomic<bool> data = true, matched = true;
  std::thread t1([&] { data = r->WaitAny(Millis(30000)); });
  std::thread t2([&] { matched = w->WaitForMatched(5, Millis(30000)); });
  std::this_thread::sleep_for(Millis(50));
  // WHEN the bus is woken (what the SIGINT handler does)
  const auto start = std::chrono::steady_clock::now();
  bus->Wake();
  t1.join();
  t2.join();
  // THEN both waits return false at once, and later waits do not block
  EXPECT_LT(std::chrono::steady_clock::now() - start, Millis(1000));
  EXPECT_FALSE(data);
  EXPECT_FALSE(matched);
  EXPECT_TRUE(bus->woken());
  EXPECT_FALSE(bus->WaitAny({r.get()}, Millis(5000)));
}

// Runs one short exchange on a fresh pair of buses and tears everything down.
void Exchange(proto::Vendor vendor, int domain) {
  auto a = MakeBus(vendor, domain, "a"), b = MakeBus(vendor, domain, "b");
  auto w = a->Writer<ActionMsg>(Topic::kAction);
  auto r = b->Reader<ActionMsg>(Topic::kAction);
  ASSERT_TRUE(w->WaitForMatched(1, Millis(8000)));
  ASSERT_TRUE(r->WaitForMatched(1, Millis(8000)));
  ASSERT_TRUE(w->Write(testing::Action(0, 0, 1, 8)));
  std::vector<ActionMsg> got;
  ASSERT_TRUE(testing::TakeAtLeast(r.get(), 1, &got));
  a->Wake();
  b->Wake();
}

TEST_P(BusConformance, ShutdownLeavesNoThreadsBehind) {
  // GIVEN the vendor's process-wide threads already started (log, SHM watchdog)
  Exchange(GetParam(), domain_);
  const int baseline = testing::ThreadCount();
  // WHEN two more participants exchange a sample and are destroyed
  Exchange(GetParam(), domain_);
  // THEN the thread count returns to the baseline (every thread joined)
  const auto deadline = std::chrono::steady_clock::now() + Millis(3000);
  while (testing::ThreadCount() > baseline && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(Millis(20));
  EXPECT_EQ(testing::ThreadCount(), baseline);
}

TEST_P(BusConformance, RejectsWrongTypeForTopic) {
  auto bus = NewBus("node");
  EXPECT_THROW(bus->Writer<ActionMsg>(Topic::kObservation), std::invalid_argument);
  EXPECT_THROW(bus->Reader<GradientMsg>(Topic::kWeights), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Backends, BusConformance,
                         ::testing::Values(proto::INPROC, proto::FASTDDS, proto::CYCLONEDDS),
                         [](const auto& info) { return std::string(VendorName(info.param)); });

}  // namespace
}  // namespace uavloc::bus
