// The agent side of one drone in one env: its map replica, its observation and
// its reward, computed only from its SensorReadings and the replica (DESIGN §2).
// Order within a step (so all agents agree, in-process and over DDS):
//   1. OnStep(reading)     reward from the replica state *before* this move,
//                          then the own visit and sensing are recorded;
//   2. peers' MapDeltas merged into replica();
//   3. Observe(reading)    the next observation.
#pragma once

#include <span>

#include "common/map_replica.h"
#include "common/proto/config.pb.h"
#include "common/sensor.h"

namespace uavloc {

inline constexpr int kBaseObsDim = 17;       // 8 obstacle flags, 8 neighbour states / 4, signal
inline constexpr int kNeighbourObsDim = 21;  // + 4 quadrant flags (NE, NW, SW, SE)
inline int ObsDim(bool neighbour_inputs) { return neighbour_inputs ? kNeighbourObsDim : kBaseObsDim; }

class DroneView {
 public:
  DroneView(const proto::EnvConfig& env, bool neighbour_inputs);

  // First reading of an episode: clears the replica (drones, self), records the
  // start cell as one visit and the sensed obstacles around it.
  void OnReset(const SensorReading& first, int drones, int self);
  // Reward of the step that produced `r` (DESIGN §2 table), then records the visit.
  // Finder (r.localized && r.success): exactly reward.success; other active
  // drones on a success step: their step reward + reward.success. A crash pays
  // reward.crash only (nothing recorded); a drone already out pays 0.
  float OnStep(const SensorReading& r);
  // Writes obs_dim() floats to out[0..obs_dim()) (nothing if out is shorter).
  // Layout: [0,8) obstacle flags, [8,16) replica state of each neighbour / 4
  // (off map = obstacle = 0.25), [16] signal, [17,21) quadrant flags NE NW SW SE.
  void Observe(const SensorReading& r, std::span<float> out) const;

  int obs_dim() const { return obs_dim_; }
  MapReplica& replica() { return replica_; }
  const MapReplica& replica() const { return replica_; }

 private:
  proto::RewardConfig reward_;
  int obs_dim_;
  MapReplica replica_;
};

}  // namespace uavloc
