// One drone's agent (contract in drone_agent.h): its peers' MapDeltas —
// buffered on arrival, merged when this agent reaches their (tick, phase),
// in sender order and over the links that were up (env.links).
#include "agent/learned/drone_agent.h"

#include <algorithm>

namespace uavloc {

bool DroneAgent::AddPeerDelta(const bus::MapDeltaMsg& msg) {
  if (msg.world_id != world_id_ || msg.drone_id == drone_ || msg.drone_id < 0 ||
      msg.drone_id >= drones_)
    return false;
  const size_t p = size_t(msg.drone_id);
  int phase = 0;
  if (msg.tick > peer_tick_[p]) {
    peer_tick_[p] = msg.tick;
    peer_phase_[p] = 0;
  } else if (msg.tick == peer_tick_[p]) {
    phase = ++peer_phase_[p];
  }  // else a late message: due at once (its merge is harmless, CRDT)
  if (!share_) return true;
  // A bounded buffer: a hostile flood evicts the oldest (CRDT: only delays state).
  const size_t cap = size_t(4 * drones_ * (delay_ + 2));
  Pending* slot = nullptr;
  for (Pending& s : pending_)
    if (!s.used && (slot == nullptr)) slot = &s;
  if (slot == nullptr && pending_.size() < cap) slot = &pending_.emplace_back();
  if (slot == nullptr) {
    slot = &*std::min_element(pending_.begin(), pending_.end(),
                              [](const Pending& a, const Pending& b) {
                                return a.tick < b.tick || (a.tick == b.tick && a.phase < b.phase);
                              });
    ++dropped_deltas_;
  }
  slot->msg = msg;  // copy-assign reuses the slot's buffers
  if (drop_ > 0.f) {
    std::uniform_real_distribution<double> u(0, 1);
    auto& env = slot->msg.env;
    const auto kept = std::remove_if(env.begin(), env.end(),
                                     [&](const bus::EnvMapDelta&) { return u(drop_rng_) < drop_; });
    dropped_deltas_ += env.end() - kept;
    env.erase(kept, env.end());
  }
  slot->tick = msg.tick;
  slot->phase = phase;
  slot->used = true;
  return true;
}

bool DroneAgent::PeerReady(int p) const {
  if (p < 0 || p >= drones_ || p == drone_) return true;
  return peer_tick_[size_t(p)] > tick_ ||
         (peer_tick_[size_t(p)] == tick_ && peer_phase_[size_t(p)] >= phase_);
}

bool DroneAgent::PeersReady(std::span<const uint8_t> wait_for) const {
  if (!share_) return true;
  for (int p = 0; p < drones_ && p < int(wait_for.size()); ++p)
    if (wait_for[size_t(p)] && !PeerReady(p)) return false;
  return true;
}

// Due deltas merge in (tick, phase, sender) order, as DeltaExchange merges
// them: the replica's contents do not depend on the order (CRDT), but what it
// logs of peers' readings and queues for relaying (env.links.relay) does.
// With env.links, an env's delta merges only when its link to us was up at
// that step (DroneView::Hears: the reading of this tick, or of the new
// episode's start for a start delta).
void DroneAgent::MergeDue() {
  due_.clear();
  for (Pending& s : pending_) {
    if (!s.used) continue;
    const int64_t due = s.tick + delay_;
    if (due > tick_ || (due == tick_ && s.phase > phase_)) continue;
    due_.push_back(&s);
  }
  std::sort(due_.begin(), due_.end(), [](const Pending* a, const Pending* b) {
    if (a->tick != b->tick) return a->tick < b->tick;
    if (a->phase != b->phase) return a->phase < b->phase;
    return a->msg.drone_id < b->msg.drone_id;
  });
  for (Pending* s : due_) {
    for (const bus::EnvMapDelta& d : s->msg.env) {
      if (d.env >= envs_ || !views_[d.env].Hears(s->msg.drone_id)) continue;
      views_[d.env].replica().Merge(d.delta);  // other episodes: refused
    }
    s->used = false;
  }
}

}  // namespace uavloc
