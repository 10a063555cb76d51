// Relayed MapDeltas (env.links.relay; common/map/map_replica.h and
// map_replica_relay.cc, docs/links.md): replicas of a swarm whose links change
// every tick converge to one state under loss, duplication and reordering; a
// drone cut off converges once it hears anyone again; news crosses several
// hops; the relay budget holds.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include "agent/learned/delta_exchange.h"
#include "common/map/map_replica.h"

namespace uavloc {
namespace {

constexpr int kSide = 12;

// A swarm of replicas, each drone flying a random walk, and a lossy network.
struct Swarm {
  int n, every, budget, cell_bytes;
  std::vector<MapReplica> replica;
  std::vector<Cell> at;
  struct Flight {
    int64_t due;
    int to;
    MapDelta delta;
  };
  std::vector<Flight> network;
  int64_t tick = 0;

  Swarm(int drones, int full_every, int relay_budget, bool relay, bool readings)
      : n(drones),
        every(full_every),
        budget(relay_budget),
        cell_bytes(readings ? 10 : 6),
        replica(size_t(drones)) {
    for (int d = 0; d < n; ++d) {
      replica[size_t(d)].ShareReadings(readings, readings);
      replica[size_t(d)].SetRelay(relay, budget);
      replica[size_t(d)].Reset(kSide, kSide, n, d, 1);
      at.push_back({d % kSide, (3 * d) % kSide});
      replica[size_t(d)].RecordVisit(at.back());
    }
  }

  void Fly(std::mt19937_64& rng) {
    for (int d = 0; d < n; ++d) {
      Cell& c = at[size_t(d)];
      const int a = int(rng() % kNumActions);
      c = {std::clamp(c.row + kMoveRow[a], 0, kSide - 1), std::clamp(c.col + kMoveCol[a], 0, kSide - 1)};
      MapReplica& r = replica[size_t(d)];
      r.RecordVisit(c);
      r.RecordReading(c, float(rng() % 100) / 100.f);
      std::array<uint8_t, kNumActions> obstacle{};
      obstacle[size_t(rng() % kNumActions)] = rng() % 4 == 0;
      r.RecordSensing(c, obstacle);
      r.RecordPosition(c, int32_t(tick));
    }
  }

  // One exchange over the links of `up` ([sender * n + receiver]): each copy
  // lost with `loss`, duplicated with `dup`, delayed 0..max_delay ticks, and
  // what is due merged in random order.
  void Exchange(const std::vector<uint8_t>& up, double loss, double dup, int max_delay,
                std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0, 1);
    const bool full = every > 0 && tick % every == 0;
    for (int d = 0; d < n; ++d) {
      MapDelta delta;
      replica[size_t(d)].TakeDelta(&delta, full, every > 0 ? int(tick / every) : 0);
      if (!full) {  // the budget bounds what is forwarded (full syncs add one whole state)
        int64_t relayed = 20 * int64_t(delta.relay.size());
        for (const RelaySegment& s : delta.relay)
          relayed += int64_t(s.cells) * cell_bytes + int64_t(s.obstacles) * 4;
        EXPECT_LE(relayed, budget) << "tick " << tick << " drone " << d;
      }
      for (int p = 0; p < n; ++p) {
        if (p == d || !up[size_t(d * n + p)] || u(rng) < loss) continue;
        const int copies = u(rng) < dup ? 2 : 1;
        for (int k = 0; k < copies; ++k)
          network.push_back({tick + int64_t(rng() % uint64_t(max_delay + 1)), p, delta});
      }
    }
    std::shuffle(network.begin(), network.end(), rng);
    std::vector<Flight> later;
    for (Flight& f : network) {
      if (f.due > tick) {
        later.push_back(std::move(f));
      } else {
        ASSERT_TRUE(replica[size_t(f.to)].Merge(f.delta));
      }
    }
    network = std::move(later);
    ++tick;
  }

  bool Converged() const {
    for (int d = 1; d < n; ++d)
      if (!replica[size_t(d)].SameContents(replica[0])) return false;
    return true;
  }
};

// A random connected graph on the drones not in `cut` (a random spanning tree
// plus each other edge with probability `extra`), symmetric.
std::vector<uint8_t> RandomConnected(int n, double extra, const std::vector<uint8_t>& cut,
                                     std::mt19937_64& rng) {
  std::vector<uint8_t> up(size_t(n * n), 0);
  std::vector<int> order;
  for (int d = 0; d < n; ++d)
    if (!cut[size_t(d)]) order.push_back(d);
  std::shuffle(order.begin(), order.end(), rng);
  std::uniform_real_distribution<double> u(0, 1);
  for (size_t i = 1; i < order.size(); ++i) {
    const int a = order[i], b = order[size_t(rng() % i)];
    up[size_t(a * n + b)] = up[size_t(b * n + a)] = 1;
  }
  for (int a : order)
    for (int b : order)
      if (a < b && u(rng) < extra) up[size_t(a * n + b)] = up[size_t(b * n + a)] = 1;
  return up;
}

TEST(MapRelay, ReplicasConvergeUnderRandomConnectedLinkGraphsWithLossDuplicationReordering) {
  std::mt19937_64 rng(28);
  for (int trial = 0; trial < 24; ++trial) {
    // GIVEN 3..8 drones, relaying with a small budget, full syncs every 2..5 ticks
    const int n = 3 + trial % 6;
    Swarm swarm(n, 2 + trial % 4, 48 + 16 * (trial % 3), /*relay=*/true, trial % 2 == 1);
    const std::vector<uint8_t> none(size_t(n), 0);
    // WHEN they fly 30 ticks, each tick over another connected graph with 20 %
    // loss, 20 % duplicates and up to 3 ticks of delay
    for (int t = 0; t < 30; ++t) {
      swarm.Fly(rng);
      swarm.Exchange(RandomConnected(n, 0.2, none, rng), 0.2, 0.2, 3, rng);
    }
    // AND then only talk (nothing new), still over changing graphs and loss
    int quiet = 0;
    while (!swarm.Converged() && quiet < 2000) {
      swarm.Exchange(RandomConnected(n, 0.2, none, rng), 0.2, 0.2, 3, rng);
      ++quiet;
    }
    // THEN every replica holds every drone's vectors and last position
    EXPECT_TRUE(swarm.Converged()) << "trial " << trial << ", " << n << " drones";
  }
}

TEST(MapRelay, CutOffDroneConvergesOnceItReconnects) {
  std::mt19937_64 rng(2028);
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 4 + trial % 4;
    Swarm swarm(n, 3, 64, /*relay=*/true, false);
    std::vector<uint8_t> cut(size_t(n), 0);
    const int lonely = trial % n;
    cut[size_t(lonely)] = 1;
    // GIVEN one drone that hears nobody (and nobody hears it) while all fly
    for (int t = 0; t < 25; ++t) {
      swarm.Fly(rng);
      swarm.Exchange(RandomConnected(n, 0.3, cut, rng), 0.1, 0.1, 2, rng);
    }
    // THEN it knows nothing of the others
    const MapReplica& alone = swarm.replica[size_t(lonely)];
    for (int d = 0; d < n; ++d)
      if (d != lonely) {
        EXPECT_EQ(alone.PositionStep(d), -1) << trial;
      }
    EXPECT_FALSE(swarm.Converged());
    // WHEN its links come back (random connected graphs of all drones)
    const std::vector<uint8_t> none(size_t(n), 0);
    int quiet = 0;
    while (!swarm.Converged() && quiet < 2000) {
      swarm.Exchange(RandomConnected(n, 0.2, none, rng), 0.1, 0.1, 2, rng);
      ++quiet;
    }
    // THEN all replicas, its own included, converge
    EXPECT_TRUE(swarm.Converged()) << "trial " << trial;
  }
}

TEST(MapRelay, NewsCrossesSeveralHopsOnlyWithRelaying) {
  for (const bool relay : {false, true}) {
    // GIVEN 5 drones on a line 0 - 1 - 2 - 3 - 4, no loss, no full sync after the start
    const int n = 5;
    Swarm swarm(n, 0, 1024, relay, false);
    std::vector<uint8_t> line(size_t(n * n), 0);
    for (int d = 0; d + 1 < n; ++d) line[size_t(d * n + d + 1)] = line[size_t((d + 1) * n + d)] = 1;
    std::mt19937_64 rng(5);
    // WHEN drone 0 visits a far cell and they talk for 8 ticks
    const Cell far{kSide - 1, kSide - 1};
    swarm.replica[0].RecordVisit(far);
    for (int t = 0; t < 8; ++t) swarm.Exchange(line, 0, 0, 0, rng);
    // THEN drone 4, four hops away, knows of the visit only with relaying
    EXPECT_EQ(swarm.replica[4].TotalVisits(far) > 0, relay) << relay;
    EXPECT_EQ(swarm.replica[1].TotalVisits(far), 1) << relay;  // one hop: always
  }
}

TEST(MapRelay, SegmentsSurviveTheByteCountAndMalformedOnesAreRefused) {
  // GIVEN drone 1 forwarding drone 0's visit to drone 2
  MapReplica a, b, c;
  for (MapReplica* r : {&a, &b, &c}) r->SetRelay(true, 256);
  a.Reset(4, 4, 3, 0, 1);
  b.Reset(4, 4, 3, 1, 1);
  c.Reset(4, 4, 3, 2, 1);
  a.RecordVisit({1, 1});
  a.RecordPosition({1, 1}, 0);
  MapDelta d;
  a.TakeDelta(&d, false);
  ASSERT_TRUE(b.Merge(d));
  b.TakeDelta(&d, false);
  ASSERT_EQ(d.relay.size(), 1u);
  EXPECT_EQ(d.relay[0].origin, 0);
  EXPECT_EQ(d.relay[0].cells, 1);
  EXPECT_EQ(d.relay[0].step, 0);
  // THEN the segment costs 20 B on top of the entry and its cell 6 B
  EXPECT_EQ(DeltaExchange::EnvDeltaBytes(d), 4 + 8 + 20 + 4 + 2 + 8 + 20);
  ASSERT_TRUE(c.Merge(d));
  EXPECT_EQ(c.TotalVisits({1, 1}), 1);
  EXPECT_EQ(c.PositionStep(0), 0);
  // AND segments naming the sender, another drone out of range, or more
  // entries than the delta has are refused whole
  for (RelaySegment bad : {RelaySegment{1, 1, 0, -1, -1}, RelaySegment{3, 1, 0, -1, -1},
                           RelaySegment{0, 2, 0, -1, -1}, RelaySegment{0, 0, 1, -1, -1},
                           RelaySegment{0, 1, 0, 99, 0}}) {
    MapDelta m = d;
    m.relay = {bad};
    MapReplica fresh;
    fresh.Reset(4, 4, 3, 2, 1);
    EXPECT_FALSE(fresh.Merge(m)) << bad.origin << " " << bad.cells << " " << bad.obstacles;
    EXPECT_EQ(fresh.TotalVisits({1, 1}), 0);
  }
}

}  // namespace
}  // namespace uavloc
