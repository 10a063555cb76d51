#include "tools/map_watch.h"

namespace uavloc::cli {

void MapWatch::OnObservation(const bus::ObservationMsg& m) {
  if (m.world_id != world_id_ || m.drone_id >= drones_ || size_t(env_) >= m.reading.size())
    return;
  if (m.incarnation < incarnation_) return;  // a dead world's last words
  if (m.incarnation > incarnation_) {        // a (re)started world: start afresh
    incarnation_ = m.incarnation;
    episodes_.clear();
  }
  tick_ = std::max(tick_, m.tick);
  Record(m.drone_id, m.reading[size_t(env_)]);
  for (const bus::EnvReset& r : m.reset)
    if (r.env == env_) Record(m.drone_id, r.reading);
}

void MapWatch::OnDelta(const bus::MapDeltaMsg& m) {
  if (m.world_id != world_id_ || m.incarnation != incarnation_) return;
  for (const bus::EnvMapDelta& e : m.env) {
    if (e.env != env_) continue;
    auto it = episodes_.find(e.delta.episode);
    if (it != episodes_.end()) {
      it->second.replica.Merge(e.delta);
    } else if (pending_.size() < 256) {
      pending_.push_back(e.delta);  // its episode's first observation is still in flight
    }
  }
}

const WatchedEpisode* MapWatch::Current(int64_t* id) const {
  if (episodes_.empty()) return nullptr;
  *id = episodes_.rbegin()->first;
  return &episodes_.rbegin()->second;
}

void MapWatch::Record(int drone, const SensorReading& r) {
  if (r.map_rows < 1 || r.map_cols < 1) return;
  auto [it, fresh] = episodes_.try_emplace(r.episode);
  WatchedEpisode& ep = it->second;
  if (fresh) {
    rows_ = r.map_rows, cols_ = r.map_cols;
    ep.replica.Reset(rows_, cols_, drones_, /*self=*/0, r.episode);
    ep.paths.assign(size_t(drones_), {});
    ep.active.assign(size_t(drones_), 1);
    ep.heard.assign(size_t(drones_), 0);
    // Keep the two newest episodes. A late first reading of an episode older
    // than both is dropped, not kept: erasing the oldest would then free the
    // very entry `ep` refers to (it did, under pause / resume).
    while (episodes_.size() > 2) {
      if (episodes_.begin() == it) {
        episodes_.erase(it);
        return;
      }
      episodes_.erase(episodes_.begin());
    }
    for (size_t i = 0; i < pending_.size();) {
      if (pending_[i].episode == r.episode) {
        ep.replica.Merge(pending_[i]);
        pending_.erase(pending_.begin() + ptrdiff_t(i));
      } else {
        ++i;
      }
    }
  }
  ep.step = std::max(ep.step, r.step);
  if (r.step == 0 || r.active) ep.paths[size_t(drone)].push_back(r.position);
  ep.active[size_t(drone)] = r.active;
  ep.heard[size_t(drone)] = r.heard;
  if (r.success && r.localized) ep.found_by = drone;
  if (r.done) ep.done = true, ep.success = r.success;
}

}  // namespace uavloc::cli
