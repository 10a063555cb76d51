// The map replica CRDT (common/map/map_replica.h, DESIGN §4): visible states,
// deltas, rejection of malformed deltas, and the merge laws under random
// loss, duplication and reordering.
#include "common/map/map_replica.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <stdexcept>

namespace uavloc {
namespace {

constexpr std::array<uint8_t, kNumActions> kNoObstacle{};

TEST(MapReplica, StateFollowsTotalVisitsAndObstacles) {
  // GIVEN a 4x5 replica of drone 1 of 3
  MapReplica r;
  r.Reset(4, 5, 3, 1, 7);
  const Cell c{1, 2};
  const CellState expect[] = {kUnknown, kVisited1, kVisited2, kVisited3, kVisited3};
  for (int visits = 0; visits < 5; ++visits) {
    // WHEN the cell has `visits` visits THEN its state is 0, 2, 3, 4, 4
    EXPECT_EQ(r.State(c), expect[visits]) << visits;
    EXPECT_EQ(r.TotalVisits(c), visits);
    r.RecordVisit(c);
  }
  // Off the map is an obstacle; sensing marks the in-map obstacle neighbours only.
  EXPECT_EQ(r.State({-1, 0}), kObstacle);
  EXPECT_EQ(r.State({0, 5}), kObstacle);
  std::array<uint8_t, kNumActions> obstacle{};
  obstacle[0] = obstacle[1] = obstacle[7] = 1;  // N, NE, NW of (0, 0): off map / (-1,1) / (-1,-1)
  obstacle[2] = 1;                              // E of (0, 0): (0, 1)
  r.RecordSensing({0, 0}, obstacle);
  EXPECT_EQ(r.State({0, 1}), kObstacle);
  EXPECT_EQ(r.State({1, 1}), kUnknown);
  EXPECT_EQ(r.State({1, 0}), kUnknown);
}

TEST(MapReplica, TakeDeltaReturnsChangedCellsWithAbsoluteValues) {
  MapReplica r;
  r.Reset(3, 4, 2, 0, 1);
  r.RecordVisit({1, 1});
  r.RecordVisit({1, 1});
  r.RecordVisit({2, 3});
  std::array<uint8_t, kNumActions> obstacle{};
  obstacle[2] = 1;  // E of (1, 1) = (1, 2)
  r.RecordSensing({1, 1}, obstacle);
  MapDelta d;
  r.TakeDelta(&d, false);
  // THEN the delta holds (1,1)=2 and (2,3)=1, obstacle (1,2), drone 0, episode 1
  EXPECT_EQ(d.drone, 0);
  EXPECT_EQ(d.episode, 1);
  std::map<int, int> visits;
  for (size_t i = 0; i < d.cell.size(); ++i) visits[d.cell[i]] = d.visits[i];
  EXPECT_EQ(visits, (std::map<int, int>{{5, 2}, {11, 1}}));
  EXPECT_EQ(d.obstacle, std::vector<int32_t>{6});
  // WHEN nothing changed THEN the next delta is empty; a new visit sends the absolute count
  r.TakeDelta(&d, false);
  EXPECT_TRUE(d.cell.empty() && d.visits.empty() && d.obstacle.empty());
  r.RecordVisit({1, 1});
  r.TakeDelta(&d, false);
  EXPECT_EQ(d.cell, std::vector<int32_t>{5});
  EXPECT_EQ(d.visits, std::vector<uint16_t>{3});
  // A full delta carries the whole own state.
  r.TakeDelta(&d, true);
  EXPECT_EQ(d.cell, (std::vector<int32_t>{5, 11}));
  EXPECT_EQ(d.visits, (std::vector<uint16_t>{3, 1}));
  EXPECT_EQ(d.obstacle, std::vector<int32_t>{6});
}

// GIVEN a floor plan with two walls WHEN a replica is seeded with it THEN both
// walls read as obstacles and no delta, not even a full one, carries them
// (every drone holds the same plan); a wrongly sized plan is refused, changing nothing.
TEST(MapReplica, SeededWallsAreKnownButNotSent) {
  Grid plan(3, 4);
  plan.SetObstacle({0, 3}, true);
  plan.SetObstacle({2, 1}, true);
  MapReplica r;
  r.Reset(3, 4, 2, 0, 1);
  EXPECT_THROW(r.SeedWalls(Grid(4, 4)), std::invalid_argument);
  EXPECT_EQ(r.StateAt(3), kUnknown);
  r.SeedWalls(plan);
  EXPECT_EQ(r.State({0, 3}), kObstacle);
  EXPECT_EQ(r.State({2, 1}), kObstacle);
  EXPECT_EQ(r.State({1, 1}), kUnknown);
  MapDelta d;
  r.TakeDelta(&d, false);
  EXPECT_TRUE(d.obstacle.empty());
  r.TakeDelta(&d, true);
  EXPECT_TRUE(d.obstacle.empty());
}

TEST(MapReplica, MergeSumsVisitsOverDrones) {
  MapReplica a, b;
  a.Reset(3, 3, 2, 0, 0);
  b.Reset(3, 3, 2, 1, 0);
  a.RecordVisit({1, 1});
  b.RecordVisit({1, 1});
  b.RecordVisit({1, 1});
  MapDelta d;
  b.TakeDelta(&d, false);
  ASSERT_TRUE(a.Merge(d));
  EXPECT_EQ(a.TotalVisits({1, 1}), 3);
  EXPECT_EQ(a.State({1, 1}), kVisited3);
  // An own echo changes nothing.
  a.TakeDelta(&d, true);
  MapReplica before = a;
  EXPECT_TRUE(a.Merge(d));
  EXPECT_TRUE(a.SameContents(before));
}

TEST(MapReplica, FirstVisitsListEachCellOnceInOrder) {
  // GIVEN drone 0's replica of a 3x3 map shared with drone 1
  MapReplica r;
  r.Reset(3, 3, 2, 0, 7);
  MapReplica peer;
  peer.Reset(3, 3, 2, 1, 7);
  // WHEN drone 0 visits (0,0) twice and (1,1), then drone 1's visits of
  // (1,1) and (2,2) are merged, twice
  r.RecordVisit({0, 0});
  r.RecordVisit({0, 0});
  r.RecordVisit({1, 1});
  peer.RecordVisit({1, 1});
  peer.RecordVisit({2, 2});
  MapDelta d;
  peer.TakeDelta(&d, true);
  ASSERT_TRUE(r.Merge(d));
  ASSERT_TRUE(r.Merge(d));
  // THEN each visited cell is listed once, in first-visit order
  const std::vector<int32_t> got(r.first_visits().begin(), r.first_visits().end());
  EXPECT_EQ(got, (std::vector<int32_t>{0, 4, 8}));
  // AND a new episode starts an empty list
  r.Reset(3, 3, 2, 0, 8);
  EXPECT_TRUE(r.first_visits().empty());
}

TEST(MapReplica, MergeRejectsMalformedDeltasWithoutChange) {
  MapReplica r;
  r.Reset(3, 4, 2, 0, 5);
  r.RecordVisit({0, 0});
  const MapReplica before = r;
  auto make = [](int drone, int64_t episode, std::vector<int32_t> cell, std::vector<uint16_t> v,
                 std::vector<int32_t> obs) {
    MapDelta d;
    d.drone = drone;
    d.episode = episode;
    d.cell = std::move(cell);
    d.visits = std::move(v);
    d.obstacle = std::move(obs);
    return d;
  };
  struct Case {
    MapDelta d;
    const char* why;
  };
  const Case cases[] = {
      {make(2, 5, {1}, {1}, {}), "drone = drones"},
      {make(-1, 5, {1}, {1}, {}), "negative drone"},
      {make(1, 5, {1, 12}, {1, 1}, {}), "cell = rows * cols"},
      {make(1, 5, {1, -1}, {1, 1}, {}), "negative cell"},
      {make(1, 5, {1}, {1}, {3, 12}), "obstacle cell out of range"},
      {make(1, 5, {1, 2}, {1}, {}), "fewer visits than cells"},
      {make(1, 5, {1}, {1, 2}, {}), "more visits than cells"},
      {make(1, 4, {1}, {1}, {}), "another episode"},
  };
  for (const Case& c : cases) {
    MapReplica t = r;
    EXPECT_FALSE(t.Merge(c.d)) << c.why;
    EXPECT_TRUE(t.SameContents(before)) << c.why;
  }
  EXPECT_TRUE(r.Merge(make(1, 5, {1, 11}, {2, 1}, {3})));
  EXPECT_EQ(r.State({0, 1}), kVisited2);
  EXPECT_EQ(r.State({0, 3}), kObstacle);
}

TEST(MapReplica, ResetRejectsBadShapes) {
  MapReplica r;
  EXPECT_THROW(r.Reset(0, 4, 1, 0, 0), std::invalid_argument);
  EXPECT_THROW(r.Reset(4, 2000, 1, 0, 0), std::invalid_argument);
  EXPECT_THROW(r.Reset(4, 4, 0, 0, 0), std::invalid_argument);
  EXPECT_THROW(r.Reset(4, 4, 2, 2, 0), std::invalid_argument);
  EXPECT_THROW(r.Reset(4, 4, 256, 0, 0), std::invalid_argument);
}

// ---------------------------------------------------------------- merge laws
constexpr int kRows = 5, kCols = 6, kDrones = 3;

// Random flights of kDrones drones: every delta each one published, in order,
// and each drone's final full state (its anti-entropy delta).
struct Flight {
  std::vector<MapDelta> deltas;
  std::vector<MapDelta> finals;
};
// With `readings` (env.share_readings) every visit also records a reading.
Flight RandomFlight(std::mt19937_64& rng, int steps, bool readings = false) {
  std::vector<MapReplica> own(kDrones);
  for (int d = 0; d < kDrones; ++d) {
    own[size_t(d)].ShareReadings(readings, false);
    own[size_t(d)].Reset(kRows, kCols, kDrones + 1, d, 3);
  }
  Flight f;
  for (int t = 0; t < steps; ++t) {
    for (int d = 0; d < kDrones; ++d) {
      const Cell c{int(rng() % kRows), int(rng() % kCols)};
      own[size_t(d)].RecordVisit(c);
      own[size_t(d)].RecordReading(c, float(rng() % 9) / 8.f);
      std::array<uint8_t, kNumActions> obstacle{};
      obstacle[rng() % kNumActions] = rng() % 3 == 0;
      own[size_t(d)].RecordSensing(c, obstacle);
      own[size_t(d)].TakeDelta(&f.deltas.emplace_back(), rng() % 10 == 0);
    }
  }
  for (MapReplica& r : own) r.TakeDelta(&f.finals.emplace_back(), true);
  return f;
}
// An observer replica (drone kDrones, which never flies).
MapReplica Observer(bool readings = false) {
  MapReplica r;
  r.ShareReadings(readings, readings);
  r.Reset(kRows, kCols, kDrones + 1, kDrones, 3);
  return r;
}
// Per-(drone, cell) maximum of two deltas of the same drone: the join of states.
// A cell's signal sum comes with its larger visit count (the owner's later state).
MapDelta Join(const MapDelta& a, const MapDelta& b) {
  std::map<int32_t, std::pair<uint16_t, float>> v;
  std::set<int32_t> o;
  for (const MapDelta* d : {&a, &b}) {
    for (size_t i = 0; i < d->cell.size(); ++i) {
      auto& [n, s] = v[d->cell[i]];
      if (d->visits[i] > n) n = d->visits[i], s = d->signal_sum.empty() ? 0.f : d->signal_sum[i];
    }
    o.insert(d->obstacle.begin(), d->obstacle.end());
  }
  MapDelta j;
  j.drone = a.drone;
  j.episode = a.episode;
  const bool sums = !a.signal_sum.empty() || !b.signal_sum.empty();
  for (const auto& [c, ns] : v) {
    j.cell.push_back(c);
    j.visits.push_back(ns.first);
    if (sums) j.signal_sum.push_back(ns.second);
  }
  j.obstacle.assign(o.begin(), o.end());
  return j;
}

TEST(MapReplica, MergeIsIdempotentCommutativeAndAssociative) {
  std::mt19937_64 rng(42);
  for (int trial = 0; trial < 400; ++trial) {
    const bool readings = trial % 2 == 1;  // also with shared readings (V, S pairs)
    auto Observer = [readings] { return ::uavloc::Observer(readings); };
    const std::vector<MapDelta> deltas = RandomFlight(rng, 6, readings).deltas;
    const MapDelta& a = deltas[rng() % deltas.size()];
    const MapDelta& b = deltas[rng() % deltas.size()];
    const MapDelta& c = deltas[rng() % deltas.size()];
    // Idempotent: a, a == a.
    MapReplica once = Observer(), twice = Observer();
    once.Merge(a);
    twice.Merge(a);
    twice.Merge(a);
    EXPECT_TRUE(once.SameContents(twice)) << trial;
    // Commutative: a, b == b, a.
    MapReplica ab = Observer(), ba = Observer();
    ab.Merge(a);
    ab.Merge(b);
    ba.Merge(b);
    ba.Merge(a);
    EXPECT_TRUE(ab.SameContents(ba)) << trial;
    // Associative: (a ⊔ b) ⊔ c == a ⊔ (b ⊔ c), joins taken per drone.
    MapReplica left = Observer(), right = Observer();
    if (a.drone == b.drone) {
      left.Merge(Join(a, b));
    } else {
      left.Merge(a);
      left.Merge(b);
    }
    left.Merge(c);
    right.Merge(a);
    if (b.drone == c.drone) {
      right.Merge(Join(b, c));
    } else {
      right.Merge(b);
      right.Merge(c);
    }
    EXPECT_TRUE(left.SameContents(right)) << trial;
  }
}

TEST(MapReplica, LossDuplicationReorderingHealAfterFullSync) {
  std::mt19937_64 rng(2024);
  for (int trial = 0; trial < 400; ++trial) {
    const bool readings = trial % 2 == 1;
    auto Observer = [readings] { return ::uavloc::Observer(readings); };
    // GIVEN every delta of a random flight, merged in order by a reference replica
    const Flight flight = RandomFlight(rng, 12, readings);
    const std::vector<MapDelta>& deltas = flight.deltas;
    MapReplica reference = Observer();
    for (const MapDelta& d : deltas) ASSERT_TRUE(reference.Merge(d));
    // WHEN another replica gets them shuffled, some twice, some never
    std::vector<const MapDelta*> wire;
    for (const MapDelta& d : deltas) {
      const int copies = int(rng() % 4);  // 0 = dropped, 2-3 = duplicated
      for (int k = 0; k < copies; ++k) wire.push_back(&d);
    }
    std::shuffle(wire.begin(), wire.end(), rng);
    MapReplica lossy = Observer();
    for (const MapDelta* d : wire) ASSERT_TRUE(lossy.Merge(*d));
    // THEN it is never ahead of the reference ...
    for (int i = 0; i < kRows * kCols; ++i) {
      ASSERT_LE(lossy.TotalVisits({i / kCols, i % kCols}),
                reference.TotalVisits({i / kCols, i % kCols}));
    }
    // ... and one full delta per drone (anti-entropy) brings it level
    for (const MapDelta& full : flight.finals) ASSERT_TRUE(lossy.Merge(full));
    EXPECT_TRUE(lossy.SameContents(reference)) << trial;
    EXPECT_TRUE(lossy.SameState(reference)) << trial;
  }
}

TEST(MapReplica, SharedReadingsTravelWithVisitsAndRevealPeerReadings) {
  // GIVEN drone 0 sharing readings and an observer that logs peers' readings
  MapReplica own, peer = Observer(true), quiet = Observer(false);
  own.ShareReadings(true, false);
  own.Reset(kRows, kCols, kDrones + 1, 0, 3);
  const Cell c{2, 3};
  const int idx = c.row * kCols + c.col;
  // WHEN drone 0 reads 0.5 then 0.25 at c
  own.RecordVisit(c);
  own.RecordReading(c, 0.5f);
  own.RecordVisit(c);
  own.RecordReading(c, 0.25f);
  MapDelta d;
  own.TakeDelta(&d, false);
  // THEN its delta carries V = 2 and S = 0.75 for c
  ASSERT_EQ(d.cell, std::vector<int32_t>{idx});
  ASSERT_EQ(d.signal_sum, std::vector<float>{0.75f});
  // AND the observer learns two readings of mean 0.375 there, once
  ASSERT_TRUE(peer.Merge(d));
  EXPECT_FLOAT_EQ(peer.SignalSum(0, c), 0.75f);
  ASSERT_EQ(peer.peer_readings().size(), 1u);
  EXPECT_EQ(peer.peer_readings()[0].drone, 0);
  EXPECT_EQ(peer.peer_readings()[0].cell, idx);
  EXPECT_EQ(peer.peer_readings()[0].count, 2);
  EXPECT_FLOAT_EQ(peer.peer_readings()[0].mean, 0.375f);
  ASSERT_TRUE(peer.Merge(d));  // a duplicate reveals nothing new
  EXPECT_EQ(peer.peer_readings().size(), 1u);
  peer.DropPeerReadings(1);
  EXPECT_TRUE(peer.peer_readings().empty());
  // AND a replica that does not log readings keeps none
  ASSERT_TRUE(quiet.Merge(d));
  EXPECT_TRUE(quiet.peer_readings().empty());
  // AND a delta without sums (a sender that does not share) reveals no reading
  own.RecordVisit(c);
  MapDelta bare;
  own.TakeDelta(&bare, false);
  bare.signal_sum.clear();
  ASSERT_TRUE(peer.Merge(bare));
  EXPECT_TRUE(peer.peer_readings().empty());
  // AND sums of the wrong length are malformed
  MapDelta bad = d;
  bad.signal_sum.push_back(0.f);
  EXPECT_FALSE(peer.Merge(bad));
}

TEST(MapReplica, WithoutSharedReadingsDeltasCarryNoSums) {
  MapReplica own;
  own.Reset(kRows, kCols, 2, 0, 3);
  own.RecordVisit({1, 1});
  own.RecordReading({1, 1}, 0.5f);  // ignored: readings are not shared
  MapDelta d;
  own.TakeDelta(&d, true);
  EXPECT_EQ(d.cell.size(), 1u);
  EXPECT_TRUE(d.signal_sum.empty());
}

}  // namespace
}  // namespace uavloc
