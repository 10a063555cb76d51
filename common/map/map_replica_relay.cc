// Relayed deltas (env.links.relay; contract in map_replica.h, docs/links.md):
// a drone forwards what its merges raised of other drones' vectors, so that a
// reading crosses the swarm over several hops when not every drone hears
// every other. What is forwarded is absolute state, like a drone's own
// delta, so the merge stays the per-(drone, cell) maximum: a semilattice, and
// a cell forwarded twice, late or by two relays costs bytes, never
// correctness. Two parts bound the cost:
// - Per call, at most relay_budget_ bytes of queued changes, origins in turn
//   (relay_next_ rotates) and each origin's newest first: fresh news is worth
//   most, and what does not fit waits.
// - A full delta (the periodic anti-entropy) also carries one other drone's
//   whole state, in turn, outside the budget: what was lost or crowded out
//   reaches every drone within (drones - 1) full syncs per hop, for about
//   twice the cost of the full syncs without relaying.
#include "common/map/map_replica.h"

namespace uavloc {
namespace {

// EnvDeltaBytes' sizes (agent/learned/delta_exchange.h).
constexpr int kSegmentBytes = 20, kObstacleBytes = 4;

}  // namespace

void MapReplica::Queue(int origin, int32_t idx) {
  uint8_t& flag = relay_flag_[size_t(origin) * total_.size() + size_t(idx)];
  if (flag) return;
  flag = 1;
  relay_dirty_[size_t(origin)].push_back(idx);
}

void MapReplica::TakeRelayed(MapDelta* out, bool full, int sync_round) {
  const size_t cells = total_.size();
  const bool sums = share_ && !signal_sum_.empty();
  const int cell_bytes = sums ? 10 : 6;
  auto emit = [&](int origin, int32_t idx, RelaySegment* seg) {
    const size_t i = size_t(origin) * cells + size_t(idx);
    if (visits_[i] > 0) {
      out->cell.push_back(idx);
      out->visits.push_back(visits_[i]);
      if (sums) out->signal_sum.push_back(signal_sum_[i]);
      ++seg->cells;
    }
    if (obstacle_[i]) {
      out->obstacle.push_back(idx);
      ++seg->obstacles;
    }
  };
  auto open = [&](int origin) -> RelaySegment& {
    RelaySegment& seg = out->relay.emplace_back();
    seg.origin = origin;
    seg.position = position_[size_t(origin)];
    seg.step = position_step_[size_t(origin)];
    return seg;
  };
  auto forget = [&](int origin) {
    for (const int32_t idx : relay_dirty_[size_t(origin)])
      relay_flag_[size_t(origin) * cells + size_t(idx)] = 0;
    relay_dirty_[size_t(origin)].clear();
  };

  int whole = -1;  // the drone whose whole state this full delta forwards
  if (full) {
    whole = (self_ + 1 + sync_round % (drones_ - 1)) % drones_;
    RelaySegment& seg = open(whole);
    for (int32_t idx = 0; idx < int32_t(cells); ++idx) emit(whole, idx, &seg);
    if (seg.cells == 0 && seg.obstacles == 0 && seg.step < 0) out->relay.pop_back();
    forget(whole);
  }
  int budget = relay_budget_;
  for (int k = 0; k < drones_ && budget >= kSegmentBytes; ++k) {
    const int origin = (relay_next_ + k) % drones_;
    std::vector<int32_t>& queue = relay_dirty_[size_t(origin)];
    // A position alone is not worth a segment: a relayed one is always a step
    // late, and the masks and joint plans read positions of this very step.
    if (origin == self_ || origin == whole || queue.empty()) continue;
    budget -= kSegmentBytes;
    RelaySegment& seg = open(origin);
    while (!queue.empty()) {
      const int32_t idx = queue.back();
      const size_t i = size_t(origin) * cells + size_t(idx);
      const int cost = (visits_[i] > 0 ? cell_bytes : 0) + (obstacle_[i] ? kObstacleBytes : 0);
      if (cost > budget) break;
      budget -= cost;
      emit(origin, idx, &seg);
      relay_flag_[i] = 0;
      queue.pop_back();
    }
    if (seg.cells == 0 && seg.obstacles == 0) {  // nothing fitted: not worth 20 B
      out->relay.pop_back();
      budget += kSegmentBytes;
    }
  }
  relay_next_ = (relay_next_ + 1) % drones_;
}

}  // namespace uavloc
