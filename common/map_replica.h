// One drone's replica of the swarm's shared grid map: a state-based CRDT
// (DESIGN §4). Each drone d owns per-cell visit counts V[d][cell] and sensed
// obstacle bits O[d][cell]; a replica keeps a copy of every drone's vectors and
// merges a delta by per-(drone, cell) maximum. The visible cell state is
//   1 if any drone sensed an obstacle there, else by total visits sum_d V[d]:
//   0 -> 0 (unknown), 1 -> 2, 2 -> 3, >= 3 -> 4.
// Merge is idempotent, commutative and associative, so lost, duplicated or
// reordered deltas never corrupt a replica (they can only leave it behind).
// Not thread-safe; one replica per drone per env.
#pragma once

#include <cstdint>
#include <vector>

#include "common/grid.h"
#include "common/sensor.h"

namespace uavloc {

enum CellState : uint8_t { kUnknown = 0, kObstacle = 1, kVisited1 = 2, kVisited2 = 3, kVisited3 = 4 };

// Absolute state of some cells of one drone's vectors (not increments).
struct MapDelta {
  int32_t drone = 0;
  int64_t episode = 0;             // replicas drop deltas of another episode
  std::vector<int32_t> cell;       // cell indices (row * cols + col)
  std::vector<uint16_t> visits;    // V[drone][cell[i]], absolute
  std::vector<int32_t> obstacle;   // cells where drone sensed an obstacle (absolute set member)
};

class MapReplica {
 public:
  MapReplica() = default;
  // Clears the replica for a new episode on a rows x cols map with `drones` drones.
  // `self` is the owning drone (whose own vectors it records).
  void Reset(int rows, int cols, int drones, int self, int64_t episode);

  // Records the owner's own visit to `c` (+1) and the obstacles its detection
  // sensor reports around `c` (reading.obstacle, in action order; out-of-map
  // directions are not recorded as cells).
  void RecordVisit(Cell c);
  void RecordSensing(Cell c, const std::array<uint8_t, kNumActions>& obstacle);

  // Merges a delta (any drone, including our own echo). Returns false and
  // changes nothing if it is malformed (drone/cell out of range) or stale.
  bool Merge(const MapDelta& delta);

  // The owner's cells changed since the last call (absolute values), or its
  // whole state when `full`. Clears the change set.
  void TakeDelta(MapDelta* out, bool full);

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

 private:
  int rows_ = 0, cols_ = 0, drones_ = 0, self_ = 0;
  int64_t episode_ = 0;
  std::vector<uint16_t> visits_;     // [drone * cells + cell]
  std::vector<uint8_t> obstacle_;    // [drone * cells + cell]
  std::vector<uint32_t> total_;      // sum over drones of visits_, kept incrementally
  std::vector<uint8_t> any_obstacle_;  // count of drones that sensed an obstacle (bounded by drones)
  std::vector<int32_t> dirty_;       // owner's changed cells since TakeDelta
  std::vector<uint8_t> dirty_flag_;
};

}  // namespace uavloc
