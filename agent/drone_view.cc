// Observation and reward of one drone (contract in drone_view.h; the reward
// table and observation layout are DESIGN §2, after the authors' simulator
// leonfdo/Single_Multi_drone).
#include "agent/drone_view.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "common/map_io.h"

namespace uavloc {

InputGroups InputGroupsOfWidth(int dim) {
  for (const bool path : {false, true})
    for (const bool coverage : {false, true})
      for (const bool neighbour : {false, true}) {
        const InputGroups g{neighbour, coverage, path};
        if ((!path || coverage) && ObsDim(g) == dim) return g;
      }
  throw std::invalid_argument("a policy with " + std::to_string(dim) +
                              " inputs: no observation has that width (allowed: 17, 21, 25, 29, "
                              "33, 37)");
}

DroneView::DroneView(const proto::EnvConfig& env, bool neighbour_inputs)
    : DroneView(env, InputGroups{neighbour_inputs, env.coverage_inputs(), env.path_inputs()}) {}

DroneView::DroneView(const proto::EnvConfig& env, InputGroups inputs)
    : reward_(env.reward()),
      inputs_(inputs),
      obs_dim_(ObsDim(inputs)),
      ruled_out_kept_(inputs.coverage || reward_.ruled_out() != 0.f) {
  if (inputs_.path && !inputs_.coverage)
    throw std::invalid_argument("DroneView: path inputs need coverage inputs");
  if (!ruled_out_kept_) return;
  const float radius = env.signal().weak_radius();
  const int reach = int(std::floor(radius));
  for (int dr = -reach; dr <= reach; ++dr)
    for (int dc = -reach; dc <= reach; ++dc)
      if (float(dr * dr + dc * dc) <= radius * radius) cover_disk_.push_back({dr, dc});
}

void DroneView::OnReset(const SensorReading& first, int drones, int self) {
  replica_.Reset(first.map_rows, first.map_cols, drones, self, first.episode);
  if (ruled_out_kept_) {
    const size_t cells = size_t(first.map_rows) * size_t(first.map_cols);
    ruled_out_.assign(cells, 0);
    stamped_ = 0;
  }
  replica_.RecordVisit(first.position);
  replica_.RecordSensing(first.position, first.obstacle);
}

float DroneView::OnStep(const SensorReading& r) {
  if (r.crashed) return reward_.crash();
  if (!r.active) return 0.f;  // out since an earlier step: no reward, nothing sensed
  float reward = 0.f;
  if (r.success && r.localized) {
    // The finder's total is exactly the success reward (the authors' code).
    reward = reward_.success();
  } else {
    // The state the cell had before this move: the signal term is paid only on
    // unknown cells, so revisits near the target cannot farm it.
    switch (replica_.State(r.position)) {
      case kUnknown:
        reward = reward_.new_cell() + reward_.signal_scale() * r.signal;
        break;
      case kVisited1:
        reward = reward_.visited_once();
        break;
      case kVisited2:
        reward = reward_.visited_twice();
        break;
      case kVisited3:
        reward = reward_.visited_more();
        break;
      case kObstacle:
        // Unreachable with exact sensing (a free cell is never sensed as an
        // obstacle); pays like a first revisit rather than inventing a value.
        reward = reward_.visited_once();
        break;
    }
    if (reward_.ruled_out() != 0.f) reward += reward_.ruled_out() * float(NewlyRuledOut(r.position));
    if (std::any_of(r.neighbour.begin(), r.neighbour.end(), [](uint8_t f) { return f != 0; })) {
      reward += reward_.proximity();
    }
    if (r.success) reward += reward_.success();
  }
  replica_.RecordVisit(r.position);
  replica_.RecordSensing(r.position, r.obstacle);
  return reward;
}

void DroneView::Observe(const SensorReading& r, std::span<float> out) const {
  if (out.size() < size_t(obs_dim_)) return;  // contract violation: write nothing
  for (int a = 0; a < kNumActions; ++a) out[size_t(a)] = float(r.obstacle[size_t(a)]);
  for (int a = 0; a < kNumActions; ++a) {
    // Off-map neighbours read as obstacle (state 1).
    out[size_t(kNumActions + a)] = float(replica_.State(Moved(r.position, a))) / 4.f;
  }
  out[2 * kNumActions] = r.signal;
  size_t next = kBaseObsDim;
  if (inputs_.coverage) {
    CatchUpRuledOut();
    WriteCoverage(r.position, out.subspan(next, kCoverageObsDim));
    next += kCoverageObsDim;
  }
  if (inputs_.path) {
    WritePath(r.position, out.subspan(next, kPathObsDim));
    next += kPathObsDim;
  }
  if (inputs_.neighbour) {
    for (int q = 0; q < kNumQuadrants; ++q) out[next + size_t(q)] = float(r.neighbour[size_t(q)]);
  }
}

namespace {

// 1 / d for Chebyshev distances d up to the largest map side.
const std::vector<float> kInverse = [] {
  std::vector<float> v(size_t(kMaxMapSide) + 1, 0.f);
  for (size_t d = 1; d < v.size(); ++d) v[d] = 1.f / float(d);
  return v;
}();

// The move direction nearest to the offset (dr, dc) != (0, 0): 45° sectors
// centred on N, NE, E, ... (action order). tan(22.5°) = sqrt(2) - 1.
int Sector(int dr, int dc) {
  constexpr float kTan225 = 0.41421356f;
  const float ar = float(std::abs(dr)), ac = float(std::abs(dc));
  if (ar <= kTan225 * ac) return dc > 0 ? 2 : 6;  // E / W
  if (ac <= kTan225 * ar) return dr < 0 ? 0 : 4;  // N / S
  if (dr < 0) return dc > 0 ? 1 : 7;              // NE / NW
  return dc > 0 ? 3 : 5;                          // SE / SW
}

}  // namespace

// Every cell some drone has visited since the last call rules out its disk.
void DroneView::CatchUpRuledOut() const {
  const int rows = replica_.rows(), cols = replica_.cols();
  const std::span<const int32_t> visited = replica_.first_visits();
  for (; stamped_ < visited.size(); ++stamped_) {
    const int i = visited[stamped_];
    const int r0 = i / cols, c0 = i % cols;
    for (const Cell& d : cover_disk_) {
      const int r = r0 + d.row, c = c0 + d.col;
      if (r >= 0 && r < rows && c >= 0 && c < cols) ruled_out_[size_t(r * cols + c)] = 1;
    }
  }
}

bool DroneView::Open(int index) const {
  return !ruled_out_[size_t(index)] && replica_.StateAt(index) != kObstacle;
}

// Called before the visit to `at` is recorded: the disk around `at` minus what
// the replica had ruled out already (own and merged peer visits).
int DroneView::NewlyRuledOut(Cell at) const {
  CatchUpRuledOut();
  const int rows = replica_.rows(), cols = replica_.cols();
  int n = 0;
  for (const Cell& d : cover_disk_) {
    const int r = at.row + d.row, c = at.col + d.col;
    if (r >= 0 && r < rows && c >= 0 && c < cols && Open(r * cols + c)) ++n;
  }
  return n;
}

void DroneView::WriteCoverage(Cell at, std::span<float> out) const {
  const int rows = replica_.rows(), cols = replica_.cols();
  std::array<float, kNumActions> open{}, all{};
  for (int r = 0; r < rows; ++r) {
    const int dr = r - at.row;
    for (int c = 0; c < cols; ++c) {
      const int dc = c - at.col;
      if (dr == 0 && dc == 0) continue;
      const int k = Sector(dr, dc);
      const float w = kInverse[size_t(std::max(std::abs(dr), std::abs(dc)))];
      all[size_t(k)] += w;
      const int i = r * cols + c;
      if (Open(i)) open[size_t(k)] += w;
    }
  }
  for (int k = 0; k < kNumActions; ++k)
    out[size_t(k)] = all[size_t(k)] > 0.f ? open[size_t(k)] / all[size_t(k)] : 0.f;
}

// Breadth-first search from the drone over the replica's map, carrying for
// each cell the set of first moves that reach it on a shortest path. It stops
// once the layer holding the nearest open cells is complete, so it is cheap
// while unexplored area is near and scans at most the map when it is not.
void DroneView::WritePath(Cell at, std::span<float> out) const {
  std::fill(out.begin(), out.end(), 0.f);
  const int rows = replica_.rows(), cols = replica_.cols();
  const size_t cells = size_t(rows) * size_t(cols);
  if (seen_.size() < cells) {
    seen_.assign(cells, 0);
    dist_.resize(cells);
    first_moves_.resize(cells);
    search_ = 0;
  }
  if (++search_ == 0) {  // stamp wrapped: forget every old search
    std::fill(seen_.begin(), seen_.end(), 0);
    search_ = 1;
  }
  const auto blocked = [&](Cell c) { return replica_.State(c) == kObstacle; };  // off map too
  const auto crashes = [&](Cell from, int a) {
    if (blocked(Moved(from, a))) return true;
    return IsDiagonal(a) && blocked({from.row + kMoveRow[a], from.col}) &&
           blocked({from.row, from.col + kMoveCol[a]});
  };
  queue_.clear();
  const int start = at.row * cols + at.col;
  seen_[size_t(start)] = search_;
  dist_[size_t(start)] = 0;
  first_moves_[size_t(start)] = 0;
  queue_.push_back(start);
  int goal_dist = -1;
  uint8_t goal_moves = 0;
  for (size_t head = 0; head < queue_.size(); ++head) {
    const int u = queue_[head];
    const int du = dist_[size_t(u)];
    if (goal_dist >= 0 && du >= goal_dist) break;  // the goal layer is complete
    const Cell cu{u / cols, u % cols};
    for (int a = 0; a < kNumActions; ++a) {
      if (crashes(cu, a)) continue;
      const Cell cv = Moved(cu, a);
      const size_t v = size_t(cv.row * cols + cv.col);
      const uint8_t via = u == start ? uint8_t(1u << a) : first_moves_[size_t(u)];
      if (seen_[v] != search_) {
        seen_[v] = search_;
        dist_[v] = du + 1;
        first_moves_[v] = via;
        queue_.push_back(int(v));
        if (goal_dist < 0 && Open(int(v))) goal_dist = du + 1;
      } else if (dist_[v] == du + 1) {
        first_moves_[v] |= via;
      }
    }
  }
  if (goal_dist < 0) return;  // nothing left to rule out within reach
  // Cells at goal_dist were all discovered from complete layers: their move sets are final.
  for (const int v : queue_)
    if (dist_[size_t(v)] == goal_dist && Open(v)) goal_moves |= first_moves_[size_t(v)];
  for (int a = 0; a < kNumActions; ++a) out[size_t(a)] = (goal_moves >> a) & 1u ? 1.f : 0.f;
}

}  // namespace uavloc
