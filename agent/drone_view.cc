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
  for (const bool sweep : {false, true})
    for (const bool coverage : {false, true})
      for (const bool neighbour : {false, true}) {
        const InputGroups g{neighbour, coverage, sweep};
        if ((!sweep || coverage) && ObsDim(g) == dim) return g;
      }
  throw std::invalid_argument("a policy with " + std::to_string(dim) +
                              " inputs: no observation has that width (allowed: 17, 21, 25, 29, "
                              "33, 37)");
}

DroneView::DroneView(const proto::EnvConfig& env, bool neighbour_inputs)
    : DroneView(env, InputGroups{neighbour_inputs, env.coverage_inputs(), env.sweep_inputs()}) {}

DroneView::DroneView(const proto::EnvConfig& env, InputGroups inputs)
    : reward_(env.reward()),
      inputs_(inputs) {
  if (inputs_.sweep && !inputs_.coverage)
    throw std::invalid_argument("DroneView: sweep inputs need coverage inputs");
  if (!inputs_.coverage) return;
  const float radius = env.signal().weak_radius();
  const int reach = int(std::floor(radius));
  for (int dr = -reach; dr <= reach; ++dr)
    for (int dc = -reach; dc <= reach; ++dc)
      if (float(dr * dr + dc * dc) <= radius * radius) cover_disk_.push_back({dr, dc});
}

void DroneView::OnReset(const SensorReading& first, int drones, int self) {
  replica_.Reset(first.map_rows, first.map_cols, drones, self, first.episode);
  if (inputs_.coverage) {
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
  if (out.size() < size_t(obs_dim())) return;  // contract violation: write nothing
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
  if (inputs_.sweep) {
    WriteSweep(r, out.subspan(next, kSweepObsDim));
    next += kSweepObsDim;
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

// Half-width of the box whose open cells a sweep goal "sees" (the `belief`
// searcher's kGainRadius: the largest box inside the weak disc).
constexpr int kSweepBox = 4;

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

void DroneView::CatchUpRuledOut() const {
  const int rows = replica_.rows(), cols = replica_.cols();
  // Catch up: every cell some drone has visited since the last call rules out its disk.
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

// The `belief` searcher's sweep rule (agent/baseline_belief.cc) on this
// drone's own ruled-out grid: a breadth-first search over the replica for the
// reachable cell maximising open cells in its box / (moves + 1), stopping once
// no farther cell can score better. A summed-area table makes each box O(1).
void DroneView::WriteSweep(const SensorReading& r, std::span<float> out) const {
  std::fill(out.begin(), out.end(), 0.f);
  const int rows = replica_.rows(), cols = replica_.cols(), w = cols + 1;
  open_sat_.assign(size_t(rows + 1) * size_t(w), 0);
  for (int row = 0; row < rows; ++row)
    for (int col = 0; col < cols; ++col)
      open_sat_[size_t((row + 1) * w + col + 1)] =
          open_sat_[size_t(row * w + col + 1)] + open_sat_[size_t((row + 1) * w + col)] -
          open_sat_[size_t(row * w + col)] + (Open(row * cols + col) ? 1 : 0);
  const auto gain = [&](int i) {
    const int row = i / cols, col = i % cols;
    const int r0 = std::max(0, row - kSweepBox), r1 = std::min(rows, row + kSweepBox + 1);
    const int c0 = std::max(0, col - kSweepBox), c1 = std::min(cols, col + kSweepBox + 1);
    return open_sat_[size_t(r1 * w + c1)] - open_sat_[size_t(r0 * w + c1)] -
           open_sat_[size_t(r1 * w + c0)] + open_sat_[size_t(r0 * w + c0)];
  };
  constexpr double kMaxGain = (2 * kSweepBox + 1) * (2 * kSweepBox + 1);
  const ReplicaBfs::Result goal = bfs_.MaxScore(
      replica_, r, {}, [&](int i, int dist) { return gain(i) / double(dist + 1); },
      [&](int dist) { return kMaxGain / double(dist + 1); });
  if (goal.action >= 0) out[size_t(goal.action)] = 1.f;
}

}  // namespace uavloc
