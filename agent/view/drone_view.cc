// Observation and reward of one drone (contract in drone_view.h; the reward
// table and observation layout are DESIGN §2, after the authors' simulator
// leonfdo/Single_Multi_drone).
#include "agent/view/drone_view.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "common/map/map_io.h"

namespace uavloc {

InputGroups InputGroupsOfWidth(int dim) {
  std::string allowed;
  for (const bool crop : {false, true})
    for (const bool scores : {false, true})
      for (const bool joint : {false, true})
        for (const bool belief : {false, true})
          for (const bool coverage : {false, true})
            for (const bool neighbour : {false, true}) {
              const InputGroups g{neighbour, coverage, belief, joint, scores, crop};
              if ((belief && !coverage) || (joint && !belief) || (scores && !belief) ||
                  (crop && !coverage))
                continue;
              if (ObsDim(g) == dim) return g;
              allowed += (allowed.empty() ? "" : ", ") + std::to_string(ObsDim(g));
            }
  throw std::invalid_argument("a policy with " + std::to_string(dim) +
                              " inputs: no observation has that width (allowed: " + allowed + ")");
}

std::vector<int> InputColumnsIn(InputGroups from, InputGroups to) {
  const std::pair<bool, bool> groups[] = {{from.neighbour, to.neighbour},
                                          {from.coverage, to.coverage},
                                          {from.belief, to.belief},
                                          {from.joint, to.joint},
                                          {from.scores, to.scores},
                                          {from.crop, to.crop}};
  const char* names[] = {"neighbour", "coverage", "belief", "joint belief", "score", "crop"};
  for (size_t g = 0; g < std::size(groups); ++g)
    if (groups[g].first && !groups[g].second)
      throw std::invalid_argument(std::string("a policy with the ") + names[g] +
                                  " inputs cannot be read by an observation without them");
  // Observe's layout: base, coverage, belief, joint, scores, crop, quadrant flags.
  std::vector<int> out;
  int at = 0;
  const auto group = [&](bool in_from, bool in_to, int width) {
    for (int k = 0; k < width && in_from; ++k) out.push_back(at + k);
    if (in_to) at += width;
  };
  group(true, true, kBaseObsDim);
  group(from.coverage, to.coverage, kCoverageObsDim);
  group(from.belief, to.belief, kBeliefObsDim);
  group(from.joint, to.joint, kJointObsDim);
  group(from.scores, to.scores, kScoreObsDim);
  group(from.crop, to.crop, kCropObsDim);
  group(from.neighbour, to.neighbour, kNeighbourObsDim - kBaseObsDim);
  return out;
}

DroneView::DroneView(const proto::EnvConfig& env, bool neighbour_inputs)
    : DroneView(env, InputGroupsOf(env, neighbour_inputs)) {}

DroneView::DroneView(const proto::EnvConfig& env, InputGroups inputs)
    : reward_(env.reward()), inputs_(inputs) {
  if (inputs_.belief && !inputs_.coverage)
    throw std::invalid_argument("DroneView: belief inputs need coverage inputs");
  if (inputs_.joint && !inputs_.belief)
    throw std::invalid_argument("DroneView: joint belief inputs need belief inputs");
  if (inputs_.scores && !inputs_.belief)
    throw std::invalid_argument("DroneView: score inputs need belief inputs");
  if (inputs_.crop && !inputs_.coverage)
    throw std::invalid_argument("DroneView: crop inputs need coverage inputs");
  if (inputs_.joint && env.input_searcher_joint())
    throw std::invalid_argument(
        "env.input_searcher_joint with joint belief inputs (a policy of 41 or 45 inputs): the "
        "belief inputs would hold the joint plan as well; expected env.input_searcher_joint: "
        "false");
  replica_.ShareReadings(env.share_readings(), env.share_readings() && inputs_.belief);
  links_ = env.links().enabled();
  replica_.SetRelay(links_ && env.links().relay(), env.links().relay_bytes());
  if (inputs_.belief) {
    searcher_.env = env;
    searcher_.policy = MakeSearcher(env);
    if (inputs_.joint) searcher_.joint_policy = MakeSearcher(env);
  }
  if (!inputs_.coverage) return;
  const float radius = env.signal().weak_radius();
  const int reach = int(std::floor(radius));
  for (int dr = -reach; dr <= reach; ++dr)
    for (int dc = -reach; dc <= reach; ++dc)
      if (float(dr * dr + dc * dc) <= radius * radius) cover_disk_.push_back({dr, dc});
}

void DroneView::OnReset(const SensorReading& first, int drones, int self) {
  replica_.Reset(first.map_rows, first.map_cols, drones, self, first.episode);
  heard_ = first.heard;
  searcher_.peers_taken = 0;
  searcher_.episode_start = true;
  if (inputs_.coverage) {
    const size_t cells = size_t(first.map_rows) * size_t(first.map_cols);
    ruled_out_.assign(cells, 0);
    stamped_ = 0;
  }
  replica_.RecordVisit(first.position);
  replica_.RecordReading(first.position, first.signal);
  replica_.RecordSensing(first.position, first.obstacle);
  replica_.RecordPosition(first.position, first.step);
}

float DroneView::OnStep(const SensorReading& r) {
  // The peer readings the searcher took at the last decision are spent.
  replica_.DropPeerReadings(searcher_.peers_taken);
  searcher_.peers_taken = 0;
  heard_ = r.heard;
  if (r.crashed) return reward_.crash();
  if (!r.active) return 0.f;  // out since an earlier step: no reward, nothing sensed
  float reward = 0.f;
  if (r.localized) {
    // The finder's total is exactly the success reward (the authors' code);
    // with several targets (env.targets) paid once per target it finds.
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
  replica_.RecordReading(r.position, r.signal);
  replica_.RecordSensing(r.position, r.obstacle);
  replica_.RecordPosition(r.position, r.step);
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
  if (inputs_.belief) {
    const size_t joint = inputs_.joint ? kJointObsDim : 0;
    const size_t scores = inputs_.scores ? kScoreObsDim : 0;
    WriteBelief(r, out.subspan(next, kBeliefObsDim), out.subspan(next + kBeliefObsDim, joint),
                out.subspan(next + kBeliefObsDim + joint, scores));
    next += kBeliefObsDim + joint + scores;
  }
  if (inputs_.crop) {
    WriteCrop(r.position, out.subspan(next, kCropObsDim));
    next += kCropObsDim;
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

void DroneView::WriteCrop(Cell at, std::span<float> out) const {
  std::fill(out.begin(), out.end(), 0.f);
  const int rows = replica_.rows(), cols = replica_.cols();
  const auto slot = [&](int dr, int dc, int channel) -> float& {
    const int cell = (dr + kCropRadius) * kCropSide + (dc + kCropRadius);
    return out[size_t(cell * kCropChannels + channel)];
  };
  for (int dr = -kCropRadius; dr <= kCropRadius; ++dr)
    for (int dc = -kCropRadius; dc <= kCropRadius; ++dc) {
      const int r = at.row + dr, c = at.col + dc;
      if (r < 0 || r >= rows || c < 0 || c >= cols) {
        slot(dr, dc, 0) = 1.f;  // off the map reads as a wall, as the base inputs do
        continue;
      }
      const int i = r * cols + c;
      if (replica_.StateAt(i) == kObstacle) slot(dr, dc, 0) = 1.f;
      else if (!ruled_out_[size_t(i)]) slot(dr, dc, 1) = 1.f;
    }
  for (int d = 0; d < replica_.drones(); ++d) {
    Cell p;
    if (d == replica_.self() || !replica_.PositionAt(d, replica_.PositionStep(d), &p)) continue;
    const int dr = p.row - at.row, dc = p.col - at.col;
    if (std::abs(dr) <= kCropRadius && std::abs(dc) <= kCropRadius) slot(dr, dc, 2) = 1.f;
  }
}

}  // namespace uavloc
