// The swarm's shared map as the wire carries it, for `uavloc watch` and
// `uavloc serve`: one world's env rebuilt from the agents' MapDeltas with the
// drones' own CRDT (common/map/map_replica.h: per-(drone, cell) maximum), the
// paths from the world's Observations; one replica per episode, so the
// trailing deltas of an episode that just ended still land in it. No message
// names the target's cell: a finder is known by its `localized` flag only.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "common/bus/messages.h"
#include "common/map/map_replica.h"

namespace uavloc::cli {

struct WatchedEpisode {
  MapReplica replica;
  std::vector<std::vector<Cell>> paths;  // per drone, start first (as trainer/evaluate.cc)
  std::vector<uint8_t> active;           // per drone, as of its latest reading
  std::vector<uint32_t> heard;           // per drone, its latest SensorReading::heard (env.links)
  int step = 0;                          // latest step seen
  bool done = false, success = false;
  int found_by = -1;  // the drone whose reading said `localized` when the swarm succeeded
};

class MapWatch {
 public:
  MapWatch(int world_id, int env, int drones) : world_id_(world_id), env_(env), drones_(drones) {}

  // Observations first: they create the episode a delta belongs to.
  void OnObservation(const bus::ObservationMsg& m);
  void OnDelta(const bus::MapDeltaMsg& m);

  // The newest episode and its id (nullptr before the first observation).
  const WatchedEpisode* Current(int64_t* id) const;
  int world_id() const { return world_id_; }
  int env() const { return env_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int64_t tick() const { return tick_; }

 private:
  void Record(int drone, const SensorReading& r);

  int world_id_, env_, drones_;
  int64_t incarnation_ = -1, tick_ = -1;
  int rows_ = 0, cols_ = 0;
  std::map<int64_t, WatchedEpisode> episodes_;
  std::vector<MapDelta> pending_;
};

}  // namespace uavloc::cli
