// The map replica CRDT (contract in map_replica.h; DESIGN §4). Each drone's
// vectors only grow (visit counts are monotone, obstacle bits never clear), so
// the per-(drone, cell) maximum is a join-semilattice merge: idempotent,
// commutative and associative (Shapiro et al. 2011, "Conflict-free Replicated
// Data Types", state-based G-Counter). total_ and any_obstacle_ are kept in
// step with every change so the visible state is O(1) per cell.
#include "common/map/map_replica.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "common/map/map_io.h"

namespace uavloc {

void MapReplica::Reset(int rows, int cols, int drones, int self, int64_t episode) {
  if (rows < 1 || rows > kMaxMapSide || cols < 1 || cols > kMaxMapSide) {
    throw std::invalid_argument("MapReplica::Reset: map size " + std::to_string(rows) + "x" +
                                std::to_string(cols) + " is out of range; expected 1.." +
                                std::to_string(kMaxMapSide) + " per side");
  }
  if (drones < 1 || drones > kMaxDrones || self < 0 || self >= drones) {
    throw std::invalid_argument(
        "MapReplica::Reset: drones " + std::to_string(drones) + ", self " + std::to_string(self) +
        "; expected 1 <= drones <= " + std::to_string(kMaxDrones) + " and 0 <= self < drones");
  }
  rows_ = rows;
  cols_ = cols;
  drones_ = drones;
  self_ = self;
  episode_ = episode;
  const size_t cells = size_t(rows) * size_t(cols);
  visits_.assign(cells * size_t(drones), 0);
  obstacle_.assign(cells * size_t(drones), 0);
  signal_sum_.assign(share_ || log_peers_ ? cells * size_t(drones) : 0, 0.f);
  peer_readings_.clear();
  total_.assign(cells, 0);
  any_obstacle_.assign(cells, 0);
  dirty_flag_.assign(cells, 0);
  dirty_.clear();
  dirty_.reserve(cells);
  first_visits_.clear();
  first_visits_.reserve(cells);
  position_.assign(size_t(drones), -1);
  position_step_.assign(size_t(drones), -1);
  // With two drones the only peer is the only other origin: nothing to relay.
  relaying_ = relay_on_ && drones >= 3;
  relay_flag_.assign(relaying_ ? cells * size_t(drones) : 0, 0);
  relay_dirty_.resize(size_t(drones));
  for (auto& q : relay_dirty_) q.clear();
  relay_next_ = 0;
}

void MapReplica::RecordVisit(Cell c) {
  if (c.row < 0 || c.row >= rows_ || c.col < 0 || c.col >= cols_) return;
  const int idx = c.row * cols_ + c.col;
  uint16_t& v = visits_[size_t(self_) * total_.size() + size_t(idx)];
  if (v == std::numeric_limits<uint16_t>::max()) return;
  ++v;
  if (total_[size_t(idx)]++ == 0) first_visits_.push_back(idx);  // capacity reserved in Reset
  if (!dirty_flag_[size_t(idx)]) {
    dirty_flag_[size_t(idx)] = 1;
    dirty_.push_back(idx);  // capacity reserved in Reset: no allocation
  }
}

void MapReplica::RecordReading(Cell c, float signal) {
  if (signal_sum_.empty() || c.row < 0 || c.row >= rows_ || c.col < 0 || c.col >= cols_) return;
  const size_t i = size_t(self_) * total_.size() + size_t(c.row * cols_ + c.col);
  if (visits_[i] < std::numeric_limits<uint16_t>::max()) signal_sum_[i] += signal;
}

float MapReplica::SignalSum(int drone, Cell c) const {
  if (signal_sum_.empty() || drone < 0 || drone >= drones_ || c.row < 0 || c.row >= rows_ ||
      c.col < 0 || c.col >= cols_)
    return 0.f;
  return signal_sum_[size_t(drone) * total_.size() + size_t(c.row * cols_ + c.col)];
}

void MapReplica::RecordSensing(Cell c, const std::array<uint8_t, kNumActions>& obstacle) {
  const size_t base = size_t(self_) * total_.size();
  for (int a = 0; a < kNumActions; ++a) {
    if (!obstacle[size_t(a)]) continue;
    const Cell n = Moved(c, a);
    if (n.row < 0 || n.row >= rows_ || n.col < 0 || n.col >= cols_) continue;
    const int idx = n.row * cols_ + n.col;
    uint8_t& o = obstacle_[base + size_t(idx)];
    if (o) continue;
    o = 1;
    any_obstacle_[size_t(idx)] = 1;
    if (!dirty_flag_[size_t(idx)]) {
      dirty_flag_[size_t(idx)] = 1;
      dirty_.push_back(idx);
    }
  }
}

void MapReplica::SeedWalls(const Grid& walls) {
  // The union only, not the owner's layer: what deltas carry is what was sensed.
  if (walls.rows() != rows_ || walls.cols() != cols_)
    throw std::invalid_argument("MapReplica::SeedWalls: a " + std::to_string(walls.rows()) + " x " +
                                std::to_string(walls.cols()) + " plan for a " +
                                std::to_string(rows_) + " x " + std::to_string(cols_) + " map");
  for (int i = 0; i < walls.size(); ++i)
    if (walls.raw()[size_t(i)]) any_obstacle_[size_t(i)] = 1;
}

void MapReplica::RecordPosition(Cell c, int32_t step) {
  if (c.row < 0 || c.row >= rows_ || c.col < 0 || c.col >= cols_ || step < 0) return;
  position_[size_t(self_)] = c.row * cols_ + c.col;
  position_step_[size_t(self_)] = step;
}

bool MapReplica::PositionAt(int drone, int32_t step, Cell* c) const {
  if (drone < 0 || drone >= drones_ || step < 0 || position_step_[size_t(drone)] != step)
    return false;
  *c = {position_[size_t(drone)] / cols_, position_[size_t(drone)] % cols_};
  return true;
}

bool MapReplica::Valid(const MapDelta& delta) const {
  const int64_t cells = int64_t(total_.size());
  if (delta.episode != episode_ || delta.drone < 0 || delta.drone >= drones_ ||
      delta.cell.size() != delta.visits.size() ||
      (!delta.signal_sum.empty() && delta.signal_sum.size() != delta.cell.size())) {
    return false;
  }
  auto bad = [cells](int32_t i) { return i < 0 || int64_t(i) >= cells; };
  auto bad_register = [&](int32_t position, int32_t step) {
    return (position != -1 && bad(position)) || step < -1;
  };
  if (std::any_of(delta.cell.begin(), delta.cell.end(), bad) ||
      std::any_of(delta.obstacle.begin(), delta.obstacle.end(), bad) ||
      bad_register(delta.position, delta.step)) {
    return false;
  }
  int64_t relayed_cells = 0, relayed_obstacles = 0;
  for (const RelaySegment& r : delta.relay) {
    if (r.origin < 0 || r.origin >= drones_ || r.origin == delta.drone || r.cells < 0 ||
        r.obstacles < 0 || bad_register(r.position, r.step))
      return false;
    relayed_cells += r.cells;
    relayed_obstacles += r.obstacles;
  }
  return relayed_cells <= int64_t(delta.cell.size()) &&
         relayed_obstacles <= int64_t(delta.obstacle.size());
}

bool MapReplica::Merge(const MapDelta& delta) {
  if (!Valid(delta)) return false;
  // The sender's own entries first, then each relayed origin's (map_replica.h).
  size_t cell_at = delta.cell.size(), obstacle_at = delta.obstacle.size();
  for (const RelaySegment& r : delta.relay) cell_at -= size_t(r.cells), obstacle_at -= size_t(r.obstacles);
  MergeBlock(delta, delta.drone, 0, cell_at, 0, obstacle_at, delta.position, delta.step);
  for (const RelaySegment& r : delta.relay) {
    MergeBlock(delta, r.origin, cell_at, cell_at + size_t(r.cells), obstacle_at,
               obstacle_at + size_t(r.obstacles), r.position, r.step);
    cell_at += size_t(r.cells);
    obstacle_at += size_t(r.obstacles);
  }
  return true;
}

void MapReplica::MergeBlock(const MapDelta& delta, int origin, size_t cell_begin, size_t cell_end,
                            size_t obstacle_begin, size_t obstacle_end, int32_t position,
                            int32_t step) {
  const size_t cells = total_.size();
  const bool own = origin == self_;
  // The register's join: the later step wins; one step has one cell, the
  // larger index only breaks a tie a well-behaved sender never makes.
  int32_t& pos = position_[size_t(origin)];
  int32_t& pos_step = position_step_[size_t(origin)];
  if (position >= 0 && step >= 0 && (step > pos_step || (step == pos_step && position > pos))) {
    pos = position;
    pos_step = step;
  }
  const size_t base = size_t(origin) * cells;
  // A raise of our own vectors (our echo, e.g. after a restart) is sent again;
  // one of another drone's is forwarded (with relay on).
  auto touch = [&](int32_t idx) {
    if (own && !dirty_flag_[size_t(idx)]) {
      dirty_flag_[size_t(idx)] = 1;
      dirty_.push_back(idx);
    } else if (!own && relaying_) {
      Queue(origin, idx);
    }
  };
  for (size_t i = cell_begin; i < cell_end; ++i) {
    const int32_t idx = delta.cell[i];
    uint16_t& v = visits_[base + size_t(idx)];
    if (delta.visits[i] <= v) continue;
    if (total_[size_t(idx)] == 0) first_visits_.push_back(idx);
    total_[size_t(idx)] += uint32_t(delta.visits[i] - v);
    // The owner's (V, S) pair of its later state; a delta without sums leaves
    // S behind, so no reading is inferred from it.
    if (!delta.signal_sum.empty() && !signal_sum_.empty()) {
      signal_sum_[base + size_t(idx)] = delta.signal_sum[i];
      if (log_peers_ && !own)
        peer_readings_.push_back({origin, idx, int32_t(delta.visits[i] - v),
                                  delta.signal_sum[i] / float(delta.visits[i])});
    }
    v = delta.visits[i];
    touch(idx);
  }
  for (size_t i = obstacle_begin; i < obstacle_end; ++i) {
    const int32_t idx = delta.obstacle[i];
    uint8_t& o = obstacle_[base + size_t(idx)];
    if (o) continue;
    o = 1;
    any_obstacle_[size_t(idx)] = 1;
    touch(idx);
  }
}

void MapReplica::TakeDelta(MapDelta* out, bool full, int sync_round) {
  out->drone = self_;
  out->episode = episode_;
  out->cell.clear();
  out->visits.clear();
  out->obstacle.clear();
  out->position = position_[size_t(self_)];
  out->step = position_step_[size_t(self_)];
  out->signal_sum.clear();
  const size_t base = size_t(self_) * total_.size();
  const bool sums = share_ && !signal_sum_.empty();
  auto emit = [&](int32_t idx) {
    const uint16_t v = visits_[base + size_t(idx)];
    if (v > 0) {
      out->cell.push_back(idx);
      out->visits.push_back(v);
      if (sums) out->signal_sum.push_back(signal_sum_[base + size_t(idx)]);
    }
    if (obstacle_[base + size_t(idx)]) out->obstacle.push_back(idx);
  };
  if (full) {
    for (int32_t idx = 0; idx < int32_t(total_.size()); ++idx) emit(idx);
  } else {
    for (const int32_t idx : dirty_) emit(idx);
  }
  for (const int32_t idx : dirty_) dirty_flag_[size_t(idx)] = 0;
  dirty_.clear();
  out->relay.clear();
  if (relaying_) TakeRelayed(out, full, sync_round);
}

CellState MapReplica::StateAt(int index) const {
  if (any_obstacle_[size_t(index)]) return kObstacle;
  switch (total_[size_t(index)]) {
    case 0:
      return kUnknown;
    case 1:
      return kVisited1;
    case 2:
      return kVisited2;
    default:
      return kVisited3;
  }
}

CellState MapReplica::State(Cell c) const {
  if (c.row < 0 || c.row >= rows_ || c.col < 0 || c.col >= cols_) return kObstacle;
  return StateAt(c.row * cols_ + c.col);
}

int MapReplica::TotalVisits(Cell c) const {
  if (c.row < 0 || c.row >= rows_ || c.col < 0 || c.col >= cols_) return 0;
  return int(total_[size_t(c.row * cols_ + c.col)]);
}

bool MapReplica::SameState(const MapReplica& other) const {
  if (rows_ != other.rows_ || cols_ != other.cols_) return false;
  for (int i = 0; i < rows_ * cols_; ++i) {
    if (StateAt(i) != other.StateAt(i)) return false;
  }
  return true;
}

bool MapReplica::SameContents(const MapReplica& other) const {
  return rows_ == other.rows_ && cols_ == other.cols_ && drones_ == other.drones_ &&
         episode_ == other.episode_ && visits_ == other.visits_ && obstacle_ == other.obstacle_ &&
         signal_sum_ == other.signal_sum_ && total_ == other.total_ &&
         any_obstacle_ == other.any_obstacle_ && position_ == other.position_ &&
         position_step_ == other.position_step_;
}

}  // namespace uavloc
