// The agent side of one drone in one env: its map replica, its observation and
// its reward, computed only from its SensorReadings and the replica (DESIGN §2).
// Order within a step (so all agents agree, in-process and over DDS):
//   1. OnStep(reading)     reward from the replica state *before* this move,
//                          then the own visit and sensing are recorded;
//   2. peers' MapDeltas merged into replica();
//   3. Observe(reading)    the next observation.
#pragma once

#include <span>
#include <vector>

#include "common/config.h"
#include "common/map_replica.h"
#include "common/proto/config.pb.h"
#include "common/sensor.h"

namespace uavloc {

inline constexpr int kBaseObsDim = 17;       // 8 obstacle flags, 8 neighbour states / 4, signal
inline constexpr int kNeighbourObsDim = 21;  // + 4 quadrant flags (NE, NW, SW, SE)
inline constexpr int kCoverageObsDim = 8;    // env.coverage_inputs: one per move direction
inline int ObsDim(bool neighbour_inputs, bool coverage_inputs = false) {
  return (neighbour_inputs ? kNeighbourObsDim : kBaseObsDim) + (coverage_inputs ? kCoverageObsDim : 0);
}
// The observation width a training config implies.
inline int ObsDim(const proto::Config& config) {
  return ObsDim(NeighbourInputs(config), config.env().coverage_inputs());
}
// Whether a policy taking `dim` inputs was trained with env.coverage_inputs
// (25 = 17 + 8, 29 = 21 + 8).
inline bool HasCoverageInputs(int dim) {
  return dim == kBaseObsDim + kCoverageObsDim || dim == kNeighbourObsDim + kCoverageObsDim;
}

class DroneView {
 public:
  // `coverage_inputs` adds the 8 coverage inputs (default: env.coverage_inputs();
  // evaluation passes true for a policy trained with them).
  DroneView(const proto::EnvConfig& env, bool neighbour_inputs);
  DroneView(const proto::EnvConfig& env, bool neighbour_inputs, bool coverage_inputs);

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
  // (off map = obstacle = 0.25), [16] signal; with coverage inputs [17,25)
  // coverage per move direction (below); then, with neighbour inputs, 4 quadrant
  // flags NE NW SW SE ([17,21) without coverage inputs, [25,29) with them).
  //
  // Coverage input k (a deviation from DESIGN §2, env.coverage_inputs): over
  // the map cells c whose direction from the drone is nearest to move k (45°
  // sectors), with weight w(c) = 1 / Chebyshev distance (moves, ignoring walls),
  //   sum of w over cells not yet ruled out / sum of w over all cells,
  // where a cell is ruled out once any drone visited a cell within
  // signal.weak_radius of it (a zero signal there excludes the target; a
  // non-zero one is the signal input's business) or it is a sensed obstacle.
  // That is the one fact the `belief` searcher reasons with, summarised from
  // the replica alone; 0 where a sector has no cell. Not thread-safe (the
  // ruled-out grid is updated lazily here, also from merged peer visits).
  void Observe(const SensorReading& r, std::span<float> out) const;

  int obs_dim() const { return ObsDim(neighbour_, coverage_); }
  bool coverage_inputs() const { return coverage_; }
  MapReplica& replica() { return replica_; }
  const MapReplica& replica() const { return replica_; }

 private:
  void WriteCoverage(Cell at, std::span<float> out) const;

  proto::RewardConfig reward_;
  bool neighbour_;
  bool coverage_;
  std::vector<Cell> cover_disk_;  // offsets within signal.weak_radius
  MapReplica replica_;
  // Coverage cache (mutable: Observe is logically const; it only catches up
  // with visits the replica already holds).
  mutable std::vector<uint8_t> ruled_out_;  // [cell]
  mutable size_t stamped_ = 0;              // replica().first_visits() already in ruled_out_
};

}  // namespace uavloc
