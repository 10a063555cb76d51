// Observation and reward of one drone (contract in drone_view.h; the reward
// table and observation layout are DESIGN §2, after the authors' simulator
// leonfdo/Single_Multi_drone).
#include "agent/drone_view.h"

#include <algorithm>

namespace uavloc {

DroneView::DroneView(const proto::EnvConfig& env, bool neighbour_inputs)
    : reward_(env.reward()), obs_dim_(ObsDim(neighbour_inputs)) {}

void DroneView::OnReset(const SensorReading& first, int drones, int self) {
  replica_.Reset(first.map_rows, first.map_cols, drones, self, first.episode);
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
  if (out.size() < size_t(obs_dim_)) return;  // contract violation: write nothing
  for (int a = 0; a < kNumActions; ++a) out[size_t(a)] = float(r.obstacle[size_t(a)]);
  for (int a = 0; a < kNumActions; ++a) {
    // Off-map neighbours read as obstacle (state 1).
    out[size_t(kNumActions + a)] = float(replica_.State(Moved(r.position, a))) / 4.f;
  }
  out[2 * kNumActions] = r.signal;
  if (obs_dim_ == kNeighbourObsDim) {
    for (int q = 0; q < kNumQuadrants; ++q) {
      out[size_t(2 * kNumActions + 1 + q)] = float(r.neighbour[size_t(q)]);
    }
  }
}

}  // namespace uavloc
