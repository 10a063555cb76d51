// One drone's replica of the swarm's shared grid map: a state-based CRDT
// (DESIGN §4). Each drone d owns per-cell visit counts V[d][cell] and sensed
// obstacle bits O[d][cell]; a replica keeps a copy of every drone's vectors and
// merges a delta by per-(drone, cell) maximum. The visible cell state is
//   1 if any drone sensed an obstacle there, else by total visits sum_d V[d]:
//   0 -> 0 (unknown), 1 -> 2, 2 -> 3, >= 3 -> 4.
// Merge is idempotent, commutative and associative, so lost, duplicated or
// reordered deltas never corrupt a replica (they can only leave it behind).
// Shared readings (env.share_readings): a drone takes one signal reading per
// visit, so with V[d][cell] it also owns S[d][cell], the sum of those
// readings; the pair (V, S) of one owner grows together and merges by the
// larger V (the owner's later state), which keeps the merge a semilattice and
// lets a noisy signal be averaged (S / V) as well as an exact one.
// Not thread-safe; one replica per drone per env.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "common/grid.h"
#include "common/sensing/sensor.h"

namespace uavloc {

enum CellState : uint8_t {
  kUnknown = 0,
  kObstacle = 1,
  kVisited1 = 2,
  kVisited2 = 3,
  kVisited3 = 4
};

// Another drone's cells that the sender of a MapDelta forwards (env.links.relay,
// issue 28): the delta's cell / visits / signal_sum entries after the sender's
// own are the segments' `cells`, in segment order, and likewise its obstacle
// entries after the sender's own the segments' `obstacles`.
struct RelaySegment {
  int32_t origin = 0;     // whose vectors these are (never the sender)
  int32_t cells = 0;      // entries of cell / visits (/ signal_sum)
  int32_t obstacles = 0;  // entries of obstacle
  int32_t position = -1;  // origin's position register as the sender knows it
  int32_t step = -1;
};

// Absolute state of some cells of one drone's vectors (not increments), and
// of others' that it forwards (relay).
struct MapDelta {
  int32_t drone = 0;              // the sender; its own cells come first
  int64_t episode = 0;            // replicas drop deltas of another episode
  std::vector<int32_t> cell;      // cell indices (row * cols + col)
  std::vector<uint16_t> visits;   // V[drone][cell[i]], absolute
  std::vector<int32_t> obstacle;  // cells where drone sensed an obstacle (absolute set member)
  // Where the drone was after episode step `step`: a last-writer-wins
  // register keyed by step (env.mask_peer_moves reads it). -1 / -1: not known
  // (a drone records no position once it is out).
  int32_t position = -1;          // cell index
  int32_t step = -1;
  // S[drone][cell[i]], the sum of its readings there; empty when the sender
  // does not share readings, else as long as `cell`.
  std::vector<float> signal_sum;
  std::vector<RelaySegment> relay;  // empty: every entry is the sender's
};

// Nothing to send (the DDS agent sends no entry for it; it weighs 0 B).
inline bool DeltaEmpty(const MapDelta& d) {
  return d.cell.empty() && d.obstacle.empty() && d.relay.empty();
}

// Readings a peer took, learned from a merged delta: `count` new readings of
// mean `mean` at `cell` (count = the rise of the peer's visit count).
struct PeerReading {
  int32_t drone = 0, cell = 0, count = 0;
  float mean = 0.f;
};

class MapReplica {
 public:
  MapReplica() = default;
  // Clears the replica for a new episode on a rows x cols map with `drones` drones.
  // `self` is the owning drone (whose own vectors it records). Reuses its
  // buffers (no allocation when the size does not grow). Throws
  // std::invalid_argument unless rows, cols in 1..kMaxMapSide (map_io.h),
  // 1 <= drones <= kMaxDrones and 0 <= self < drones.
  static constexpr int kMaxDrones = 255;
  void Reset(int rows, int cols, int drones, int self, int64_t episode);

  // Records the owner's own visit to `c` (+1, saturating at 65535) and the
  // obstacles its detection sensor reports around `c` (reading.obstacle, in
  // action order; out-of-map directions are not recorded as cells). Cells off
  // the map are ignored.
  void RecordVisit(Cell c);
  // With ShareReadings: adds the owner's reading at `c` to S (call after its
  // RecordVisit(c), once per visit).
  void RecordReading(Cell c, float signal);
  // `send`: TakeDelta carries S next to V. `log_peers`: Merge records the
  // readings peers' deltas reveal in peer_readings() (for a searcher that
  // reasons with them; its consumer clears the log). Kept across Reset.
  void ShareReadings(bool send, bool log_peers) { share_ = send, log_peers_ = log_peers; }
  std::span<const PeerReading> peer_readings() const { return peer_readings_; }
  // Forgets the first n entries of the log (those already consumed).
  void DropPeerReadings(size_t n) {
    peer_readings_.erase(peer_readings_.begin(),
                         peer_readings_.begin() + std::ptrdiff_t(std::min(n, peer_readings_.size())));
  }
  float SignalSum(int drone, Cell c) const;  // S[drone][c]; 0 off the map
  // env.links.relay: TakeDelta also forwards what Merge learned of other
  // drones, newest first and origins in turn, at most `budget_bytes` of
  // MapDelta payload per call (EnvDeltaBytes' sizes: a segment 20 B, a cell
  // 6 B or 10 B with readings, an obstacle 4 B); a full delta also carries one
  // other drone's whole state, in turn (anti-entropy across hops). With two
  // drones there is nothing to relay. Takes effect at the next Reset, and
  // stays across Resets.
  void SetRelay(bool on, int budget_bytes) { relay_on_ = on, relay_budget_ = budget_bytes; }
  void RecordSensing(Cell c, const std::array<uint8_t, kNumActions>& obstacle);
  // A floor plan (uavloc eval --floor-plan): every wall of `walls` known from
  // the start. Not sent in deltas: every drone holds the same plan. Call
  // after Reset; a plan of another size than the map throws, changing nothing.
  void SeedWalls(const Grid& walls);
  // Records the owner's cell after episode step `step` (sent in every delta).
  void RecordPosition(Cell c, int32_t step);
  // Where `drone` was after episode step `step`, if a delta (or the owner)
  // said so for exactly that step; false when not known.
  bool PositionAt(int drone, int32_t step, Cell* c) const;
  // The step of `drone`'s newest position this replica knows; -1 if none
  // (the age of its newest information about that drone, docs/links.md).
  int32_t PositionStep(int drone) const {
    return drone < 0 || drone >= drones_ ? -1 : position_step_[size_t(drone)];
  }

  // Merges a delta (any drone, including our own echo) by per-(drone, cell)
  // maximum, and its position by the later step (the larger cell on a tie);
  // each relay segment likewise into its origin's vectors. Returns false and
  // changes nothing if it is malformed (drone, an origin, a cell index or a
  // position out of range, cell/visits sizes differ, segments longer than
  // the entries) or of another episode.
  // O(delta size); allocates only to grow the relay queues (SetRelay).
  bool Merge(const MapDelta& delta);

  // The owner's cells changed since the last call (absolute values), or its
  // whole state when `full`; with SetRelay, then the forwarded segments
  // (`sync_round` picks the drone whose whole state a full delta forwards:
  // the round-th other drone after the owner). Clears the change sets. `out`'s vectors are
  // overwritten and keep their capacity (reuse one MapDelta to avoid allocating).
  // Cells whose only change is a sensed obstacle appear in `obstacle` only.
  void TakeDelta(MapDelta* out, bool full, int sync_round = 0);

  // Cell indices in the order some drone first visited them (own visits and
  // merged deltas alike), since Reset: lets a reader catch up on newly
  // visited cells without scanning the map.
  std::span<const int32_t> first_visits() const { return first_visits_; }

  CellState State(Cell c) const;  // out of map -> kObstacle
  CellState StateAt(int index) const;
  int TotalVisits(Cell c) const;
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int drones() const { return drones_; }
  int self() const { return self_; }
  int64_t episode() const { return episode_; }

  // Equality of the visible map (used by CRDT property tests).
  bool SameState(const MapReplica& other) const;
  // Equality of every drone's vectors (stronger than SameState; ignores self
  // and the change set).
  bool SameContents(const MapReplica& other) const;

 private:
  int rows_ = 0, cols_ = 0, drones_ = 0, self_ = 0;
  int64_t episode_ = 0;
  std::vector<uint16_t> visits_;       // [drone * cells + cell]
  std::vector<uint8_t> obstacle_;      // [drone * cells + cell]
  std::vector<float> signal_sum_;      // [drone * cells + cell], with share_ or log_peers_
  bool share_ = false, log_peers_ = false;
  std::vector<PeerReading> peer_readings_;
  std::vector<uint32_t> total_;        // sum over drones of visits_, kept incrementally
  std::vector<uint8_t> any_obstacle_;  // 1 if any drone sensed an obstacle (bits never clear)
  std::vector<int32_t> dirty_;         // owner's changed cells since TakeDelta
  std::vector<uint8_t> dirty_flag_;
  std::vector<int32_t> first_visits_;  // see first_visits()
  std::vector<int32_t> position_, position_step_;  // [drone]: the position register
  // env.links.relay: what Merge raised of other drones since it was last sent.
  bool relay_on_ = false, relaying_ = false;  // relaying_: on, and 3 or more drones
  int relay_budget_ = 0;
  int relay_next_ = 0;                          // the origin served first next time
  std::vector<uint8_t> relay_flag_;             // [drone * cells + cell]: queued
  std::vector<std::vector<int32_t>> relay_dirty_;  // [drone]: queued cells, oldest first

  bool Valid(const MapDelta& delta) const;
  void MergeBlock(const MapDelta& delta, int origin, size_t cell_begin, size_t cell_end,
                  size_t obstacle_begin, size_t obstacle_end, int32_t position, int32_t step);
  void Queue(int origin, int32_t idx);
  void TakeRelayed(MapDelta* out, bool full, int sync_round);
};

}  // namespace uavloc
