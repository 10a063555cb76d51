// In-process MapDelta delivery between the drones of one env (DESIGN §4):
// direct merge into the peers' replicas, with the degraded-sharing options of
// the config — env.share_map() off, a delta lost with probability
// env.map_delta_drop(), delivered env.map_delta_delay() steps late — and a
// full-state delta every env.map_full_sync_every() steps (anti-entropy, so a
// lost delta is repaired); with env.links only over the links that are up,
// and relayed (docs/links.md). Used by evaluation and in-process training; the DDS
// runtime sends the same deltas as MapDelta messages instead.
#pragma once

#include <algorithm>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "agent/view/drone_view.h"
#include "common/map/map_replica.h"
#include "common/proto/config.pb.h"

namespace uavloc {

// MapDelta delivery for one env: direct merge, drop and delay.
class DeltaExchange {
 public:
  DeltaExchange(const proto::EnvConfig& env, int drones)
      : env_(env), drones_(drones), slots_(std::max(1, env.map_delta_delay() + 1)) {
    out_.resize(drones);
    pending_.resize(size_t(slots_) * drones);
    to_.assign(size_t(slots_) * drones * drones, 0);
  }
  // After every drone's OnStep of step `step` (0 = the reset). Every drone
  // takes its delta first, then each is delivered in sender order: a relay
  // (env.links.relay) forwards next step what it merged this step, as a DDS
  // agent does, which takes its delta before its peers' arrive. With
  // env.links, drone p merges d's delta only when views[p].Hears(d).
  void Exchange(int step, std::span<DroneView> views, std::mt19937_64& rng) {
    if (!env_.share_map() || drones_ < 2) return;
    const int delay = env_.map_delta_delay();
    const int every = env_.map_full_sync_every();
    const bool full = step == 0 || (every > 0 && step % every == 0);
    const int round = every > 0 ? step / every : 0;
    std::uniform_real_distribution<double> u(0, 1);
    if (delay > 0) {  // deliver what was sent `delay` steps ago
      const int slot = (step + 1) % slots_;
      for (int d = 0; d < drones_; ++d) {
        for (int p = 0; p < drones_; ++p) {
          uint8_t& flag = to_[(size_t(slot) * drones_ + d) * drones_ + p];
          if (flag) views[p].replica().Merge(pending_[size_t(slot) * drones_ + d]);
          flag = 0;
        }
      }
    }
    for (int d = 0; d < drones_; ++d) {
      views[d].replica().TakeDelta(&out_[d], full, round);
      payload_bytes_ += EnvDeltaBytes(out_[d]);
    }
    for (int d = 0; d < drones_; ++d) {
      for (int p = 0; p < drones_; ++p) {
        if (p == d || u(rng) < env_.map_delta_drop()) continue;
        if (!views[p].Hears(d)) continue;  // after the draw: drops stay as without links
        if (delay == 0) {
          views[p].replica().Merge(out_[d]);
        } else {
          const size_t slot = size_t(step % slots_);
          pending_[slot * drones_ + d] = out_[d];
          to_[(slot * drones_ + d) * drones_ + p] = 1;
        }
      }
    }
  }

  // What the deltas taken so far would weigh on the wire: the sum of
  // EnvDeltaBytes (docs/swarm-scaling.md measures it per drone and tick).
  int64_t payload_bytes() const { return payload_bytes_; }
  // The CDR payload of one drone's idl EnvMapDelta for one env (env int32,
  // episode int64, five sequence lengths, 4 B per cell, 2 B per visit count,
  // 4 B per obstacle cell, 4 B per shared signal sum, position and step 4 B
  // each, 20 B per relay segment; alignment padding of at most 6 B not
  // counted), 0 for an empty delta (the agent sends no entry for it).
  // The MapDelta message around the entries adds 28 B per drone and tick,
  // shared by all its envs.
  static int64_t EnvDeltaBytes(const MapDelta& d) {
    if (DeltaEmpty(d)) return 0;
    return 4 + 8 + 5 * 4 + 4 * int64_t(d.cell.size()) + 2 * int64_t(d.visits.size()) +
           4 * int64_t(d.obstacle.size()) + 4 * int64_t(d.signal_sum.size()) + 4 + 4 +
           20 * int64_t(d.relay.size());
  }

 private:
  int64_t payload_bytes_ = 0;
  proto::EnvConfig env_;  // a copy: callers may pass temporaries
  int drones_, slots_;
  std::vector<MapDelta> out_, pending_;  // pending_[slot * drones + sender]
  std::vector<uint8_t> to_;              // [(slot * drones + sender) * drones + recipient]
};

}  // namespace uavloc
