// Who is alive in the runtime, from the Member heartbeats (DESIGN §4: "a
// member is gone when its heartbeats stop"). A member is alive while its
// heartbeat counter keeps changing: the time of the last *change* is taken
// from our own steady clock when we see it, so no two hosts' clocks are ever
// compared, and a heartbeat that sat in a queue while we were busy does not
// keep a dead process alive for longer than one extra timeout. A member that
// announces MEMBER_LEAVING is gone at once. A restarted process (same role
// and id, larger MemberMsg::incarnation) replaces the old one; a heartbeat of
// an older incarnation that arrives late is ignored. Bus-free; not thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>

#include "common/bus/messages.h"
#include "common/bus/validate.h"

namespace uavloc {

// The runtime's agent id (GradientMsg.agent_id, MemberMsg.id): unique per
// (world, drone), below bus::kMaxAgents.
inline int32_t AgentId(int world_id, int drone) { return world_id * bus::kMaxDrones + drone; }

class Membership {
 public:
  using Clock = std::chrono::steady_clock;
  explicit Membership(std::chrono::milliseconds timeout) : timeout_(timeout) {}

  void Observe(const bus::MemberMsg& m, Clock::time_point now) {
    Entry& e = members_[Key(m.role, m.id)];
    if (e.seen && m.incarnation < e.last.incarnation) return;  // the dead process's last words
    if (!e.seen || m.heartbeat != e.last.heartbeat || m.state != e.last.state) e.changed = now;
    e.seen = true;
    e.last = m;
  }

  bool Seen(bus::MemberRole role, int32_t id) const { return Find(role, id) != nullptr; }
  // Seen, not leaving, and its heartbeat changed within the timeout.
  bool Alive(bus::MemberRole role, int32_t id, Clock::time_point now) const {
    const Entry* e = Find(role, id);
    return e != nullptr && Fresh(*e, now);
  }
  // The last heartbeat of a member, or nullptr.
  const bus::MemberMsg* Last(bus::MemberRole role, int32_t id) const {
    const Entry* e = Find(role, id);
    return e ? &e->last : nullptr;
  }
  // Whether the member's heartbeat (or state) changed at or after `t`.
  bool HeardSince(bus::MemberRole role, int32_t id, Clock::time_point t) const {
    const Entry* e = Find(role, id);
    return e != nullptr && e->changed >= t;
  }
  // Milliseconds since the member's heartbeat last changed (-1 if never seen).
  int64_t SilentMs(bus::MemberRole role, int32_t id, Clock::time_point now) const {
    const Entry* e = Find(role, id);
    if (!e) return -1;
    return std::chrono::duration_cast<std::chrono::milliseconds>(now - e->changed).count();
  }
  // f(const MemberMsg&, bool alive, int64_t silent_ms) for every member ever
  // seen (its latest incarnation), ascending (role, id): `uavloc status`
  // shows the gone ones too.
  template <class F>
  void ForEach(Clock::time_point now, F&& f) const {
    for (const auto& [key, e] : members_)
      f(e.last, Fresh(e, now),
        int64_t(std::chrono::duration_cast<std::chrono::milliseconds>(now - e.changed).count()));
  }
  // f(const MemberMsg&) for every live member of `role`, ascending id.
  template <class F>
  void ForEachAlive(bus::MemberRole role, Clock::time_point now, F&& f) const {
    for (const auto& [key, e] : members_)
      if (e.last.role == role && Fresh(e, now)) f(e.last);
  }

 private:
  struct Entry {
    bool seen = false;
    bus::MemberMsg last;
    Clock::time_point changed;
  };
  static uint64_t Key(bus::MemberRole role, int32_t id) {
    return (uint64_t(uint32_t(role)) << 32) | uint32_t(id);
  }
  const Entry* Find(bus::MemberRole role, int32_t id) const {
    auto it = members_.find(Key(role, id));
    return it == members_.end() ? nullptr : &it->second;
  }
  bool Fresh(const Entry& e, Clock::time_point now) const {
    return e.last.state != bus::MemberState::kLeaving && now - e.changed <= timeout_;
  }
  std::chrono::milliseconds timeout_;
  std::map<uint64_t, Entry> members_;
};

}  // namespace uavloc
