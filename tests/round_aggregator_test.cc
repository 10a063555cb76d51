// RoundAggregator: the trainer's per-round gradient average must be exact for
// one agent, weighted by samples, independent of arrival order, and refuse
// stale, mis-sized and duplicate gradients. Membership: heartbeat liveness.
#include "trainer/round_aggregator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "common/node/membership.h"

namespace uavloc {
namespace {

bus::GradientMsg Grad(int32_t agent, int64_t samples, std::vector<float> g, int64_t version = 5,
                      int64_t round = 2, int32_t world = 0) {
  bus::GradientMsg m;
  m.agent_id = agent;
  m.world_id = world;
  m.policy_version = version;
  m.round = round;
  m.samples = samples;
  m.grad = std::move(g);
  return m;
}

TEST(RoundAggregator, OneAgentAveragesToItsGradientBitForBit) {
  // GIVEN one agent's gradient with awkward values
  RoundAggregator agg(4);
  agg.Begin(5, 2);
  const std::vector<float> g = {0.1f, -3.3333333f, 1e-30f, 7.0e20f};
  ASSERT_EQ(agg.Offer(Grad(9, 37, g)), OfferResult::kAccepted);
  // WHEN averaged THEN the result is that gradient exactly
  std::vector<float> out(4, -1.f);
  EXPECT_EQ(agg.Average(out), 37);
  EXPECT_EQ(std::memcmp(out.data(), g.data(), sizeof(float) * 4), 0);
}

TEST(RoundAggregator, MovedInGradientIsTakenOnlyWhenAccepted) {
  // GIVEN a round of version 5 and a stale gradient offered by move
  RoundAggregator agg(2);
  agg.Begin(5, 2);
  bus::GradientMsg stale = Grad(1, 10, {1.f, 2.f}, 4);
  // WHEN it is refused THEN its values stay with the caller (still loggable)
  EXPECT_EQ(agg.Offer(std::move(stale)), OfferResult::kStale);
  EXPECT_EQ(stale.grad, (std::vector<float>{1.f, 2.f}));
  // AND an accepted one averages exactly as a copied one would
  bus::GradientMsg fresh = Grad(1, 10, {3.f, -4.f});
  EXPECT_EQ(agg.Offer(std::move(fresh)), OfferResult::kAccepted);
  std::vector<float> out(2);
  EXPECT_EQ(agg.Average(out), 10);
  EXPECT_EQ(out, (std::vector<float>{3.f, -4.f}));
}

TEST(RoundAggregator, WeightsBySamplesAndIgnoresArrivalOrder) {
  // GIVEN three agents of two worlds with different sample counts
  const std::vector<bus::GradientMsg> grads = {Grad(3, 10, {1.f, 0.f}, 5, 2, 0),
                                               Grad(1, 30, {0.f, 1.f}, 5, 2, 0),
                                               Grad(600, 60, {0.3f, -0.7f}, 5, 2, 2)};
  std::vector<float> first;
  std::vector<int> perm = {0, 1, 2};
  do {
    // WHEN they arrive in every order
    RoundAggregator agg(2);
    agg.Begin(5, 2);
    for (int i : perm) ASSERT_EQ(agg.Offer(grads[size_t(i)]), OfferResult::kAccepted);
    std::vector<float> out(2);
    ASSERT_EQ(agg.Average(out), 100);
    EXPECT_EQ(agg.agents(), (std::vector<int32_t>{1, 3, 600}));
    EXPECT_EQ(agg.worlds(), 2);
    // THEN the average is the sample-weighted one, identical bits each time
    EXPECT_NEAR(out[0], (10 * 1.0 + 60 * 0.3) / 100, 1e-7);
    EXPECT_NEAR(out[1], (30 * 1.0 - 60 * 0.7) / 100, 1e-7);
    if (first.empty()) first = out;
    EXPECT_EQ(std::memcmp(first.data(), out.data(), sizeof(float) * 2), 0);
  } while (std::next_permutation(perm.begin(), perm.end()));
}

TEST(RoundAggregator, RefusesStaleWrongSizeAndDuplicateGradients) {
  RoundAggregator agg(3);
  agg.Begin(5, 2);
  struct Case {
    const char* what;
    bus::GradientMsg msg;
    OfferResult want;
  };
  const std::vector<Case> cases = {
      {"fresh", Grad(1, 4, {1, 2, 3}), OfferResult::kAccepted},
      {"same agent again", Grad(1, 4, {9, 9, 9}), OfferResult::kDuplicate},
      {"older version", Grad(2, 4, {1, 2, 3}, 4, 2), OfferResult::kStale},
      {"newer round", Grad(2, 4, {1, 2, 3}, 5, 3), OfferResult::kStale},
      {"too short", Grad(2, 4, {1, 2}), OfferResult::kWrongSize},
      {"too long", Grad(2, 4, {1, 2, 3, 4}), OfferResult::kWrongSize},
      {"too short and stale", Grad(2, 4, {1}, 1, 1), OfferResult::kWrongSize},
  };
  // GIVEN gradients of every kind WHEN offered THEN only the fresh one counts
  for (const Case& c : cases) EXPECT_EQ(agg.Offer(c.msg), c.want) << c.what;
  EXPECT_EQ(agg.count(), 1);
  EXPECT_EQ(agg.stale(), 2);
  EXPECT_EQ(agg.wrong_size(), 3);
  EXPECT_EQ(agg.duplicates(), 1);
  std::vector<float> out(3);
  agg.Average(out);
  EXPECT_EQ(out, (std::vector<float>{1, 2, 3})) << "the duplicate did not replace the first";
}

TEST(RoundAggregator, BeginDropsTheLastRoundAndReusesBuffers) {
  RoundAggregator agg(2);
  agg.Begin(0, 0);
  agg.Offer(Grad(1, 1, {1, 1}, 0, 0));
  // WHEN the next round begins THEN nothing of the last one is averaged
  agg.Begin(1, 1);
  std::vector<float> out = {7, 7};
  EXPECT_EQ(agg.Average(out), 0);
  EXPECT_EQ(out, (std::vector<float>{7, 7})) << "untouched without gradients";
  EXPECT_EQ(agg.Offer(Grad(1, 1, {1, 1}, 0, 0)), OfferResult::kStale);
  EXPECT_EQ(agg.Offer(Grad(2, 1, {2, 4}, 1, 1)), OfferResult::kAccepted);
  agg.Average(out);
  EXPECT_EQ(out, (std::vector<float>{2, 4}));
}

TEST(RoundAggregator, MeanStatsWeightBySamplesAndSumEpisodes) {
  RoundAggregator agg(1);
  agg.Begin(5, 2);
  bus::GradientMsg a = Grad(1, 1, {0}), b = Grad(2, 3, {0});
  a.stats.policy_loss = 4, b.stats.policy_loss = 0;
  a.stats.episodes = 2, b.stats.episodes = 5;
  agg.Offer(a);
  agg.Offer(b);
  const bus::RolloutStats s = agg.MeanStats();
  EXPECT_FLOAT_EQ(s.policy_loss, 1.f);
  EXPECT_EQ(s.episodes, 7);
}

TEST(RoundAggregator, MeanStatsWeightTheImitationTermsByLabels) {
  RoundAggregator agg(1);
  agg.Begin(5, 2);
  // c has many samples but no label: it must not pull the means to 0.
  bus::GradientMsg a = Grad(1, 10, {0}), b = Grad(2, 10, {0}), c = Grad(3, 80, {0});
  a.stats.labelled = 1, a.stats.teacher_agreement = 1.f, a.stats.imitation_loss = 2.f;
  b.stats.labelled = 3, b.stats.teacher_agreement = 0.5f, b.stats.imitation_loss = 6.f;
  for (const auto& g : {a, b, c}) ASSERT_EQ(agg.Offer(g), OfferResult::kAccepted);
  const bus::RolloutStats s = agg.MeanStats();
  EXPECT_EQ(s.labelled, 4);
  EXPECT_FLOAT_EQ(s.teacher_agreement, (1 * 1.f + 3 * 0.5f) / 4);
  EXPECT_FLOAT_EQ(s.imitation_loss, (1 * 2.f + 3 * 6.f) / 4);
}

TEST(Membership, AliveWhileHeartbeatsChangeGoneAfterTimeoutOrLeaving) {
  using namespace std::chrono_literals;
  Membership m(100ms);
  const auto t0 = Membership::Clock::now();
  bus::MemberMsg hb;
  hb.role = bus::MemberRole::kAgent;
  hb.id = 4;
  hb.state = bus::MemberState::kRunning;
  EXPECT_FALSE(m.Alive(bus::MemberRole::kAgent, 4, t0)) << "never seen";
  m.Observe(hb, t0);
  EXPECT_TRUE(m.Alive(bus::MemberRole::kAgent, 4, t0 + 90ms));
  // GIVEN the same heartbeat counter seen again later (a queued sample)
  m.Observe(hb, t0 + 90ms);
  // THEN it does not refresh the member: it is gone after the timeout
  EXPECT_FALSE(m.Alive(bus::MemberRole::kAgent, 4, t0 + 150ms));
  hb.heartbeat = 1;
  m.Observe(hb, t0 + 150ms);
  EXPECT_TRUE(m.Alive(bus::MemberRole::kAgent, 4, t0 + 200ms)) << "back with a new heartbeat";
  EXPECT_EQ(m.SilentMs(bus::MemberRole::kAgent, 4, t0 + 200ms), 50);
  // (the trainer's test of news newer than a gradient that came at t0 + 120 / 160 ms)
  EXPECT_TRUE(m.HeardSince(bus::MemberRole::kAgent, 4, t0 + 120ms));
  EXPECT_FALSE(m.HeardSince(bus::MemberRole::kAgent, 4, t0 + 160ms));
  EXPECT_FALSE(m.HeardSince(bus::MemberRole::kAgent, 5, t0)) << "never seen";
  hb.state = bus::MemberState::kLeaving;
  m.Observe(hb, t0 + 210ms);
  EXPECT_FALSE(m.Alive(bus::MemberRole::kAgent, 4, t0 + 210ms)) << "leaving is gone at once";
  int alive = 0;
  m.ForEachAlive(bus::MemberRole::kAgent, t0 + 210ms, [&](const bus::MemberMsg&) { ++alive; });
  EXPECT_EQ(alive, 0);
}

TEST(RoundAggregator, AGradientOfAnEarlierTrainerProcessIsStale) {
  // GIVEN a resumed trainer (incarnation 200) back at version 5, round 5
  RoundAggregator agg(3);
  agg.Begin(5, 5, 200);
  bus::GradientMsg g = Grad(1, 4, {1, 2, 3}, 5, 5);
  // WHEN an agent answers version 5 of the dead trainer (incarnation 100)
  g.trainer_incarnation = 100;
  // THEN the equal version number does not make it count
  EXPECT_EQ(agg.Offer(g), OfferResult::kStale);
  g.trainer_incarnation = 200;
  EXPECT_EQ(agg.Offer(g), OfferResult::kAccepted);
}

TEST(Membership, ARestartedProcessReplacesTheOldOneWhoseLateWordsAreIgnored) {
  using namespace std::chrono_literals;
  Membership m(100ms);
  const auto t0 = Membership::Clock::now();
  bus::MemberMsg old_world;
  old_world.role = bus::MemberRole::kWorld;
  old_world.state = bus::MemberState::kRunning;
  old_world.heartbeat = 40;
  old_world.incarnation = 1000;
  m.Observe(old_world, t0);
  // GIVEN the world restarted: a new incarnation, heartbeats from 0, JOINING
  bus::MemberMsg new_world = old_world;
  new_world.incarnation = 2000;
  new_world.heartbeat = 0;
  new_world.state = bus::MemberState::kJoining;
  m.Observe(new_world, t0 + 10ms);
  // WHEN a heartbeat of the dead process arrives late
  old_world.heartbeat = 41;
  m.Observe(old_world, t0 + 20ms);
  // THEN the member is the new process
  ASSERT_NE(m.Last(bus::MemberRole::kWorld, 0), nullptr);
  EXPECT_EQ(m.Last(bus::MemberRole::kWorld, 0)->incarnation, 2000);
  EXPECT_EQ(m.Last(bus::MemberRole::kWorld, 0)->state, bus::MemberState::kJoining);
  EXPECT_EQ(m.SilentMs(bus::MemberRole::kWorld, 0, t0 + 20ms), 10) << "the late word refreshed nothing";
}

}  // namespace
}  // namespace uavloc
