// The world process: one tick's readings out and actions in — re-sending
// to drones that did not answer, declaring silent agents gone (class in
// world_node_internal.h).
#include <algorithm>

#include "world/starting_plans.h"
#include "world/world_node_internal.h"

namespace uavloc::node {

void WorldNode::FillObservations() {
  const auto& finished = world_->finished();
  for (int d = 0; d < drones_; ++d) {
    bus::ObservationMsg& m = obs_[size_t(d)];
    m.tick = tick_;
    for (int e = 0; e < envs_; ++e) m.reading[size_t(e)] = world_->Final(e, d);
    m.reset.resize(finished.size());
    for (size_t i = 0; i < finished.size(); ++i) {
      m.reset[i].env = finished[i].env;
      m.reset[i].reading = world_->Current(finished[i].env, d);
    }
  }
  if (!cfg_.env().floor_plan()) return;
  // Packed once, sent to every drone.
  StartingPlans(*world_, tick_ == 0, &obs_[0].plan);
  for (int d = 1; d < drones_; ++d) obs_[size_t(d)].plan = obs_[0].plan;
}

void WorldNode::Publish(bool only_missing) {
  for (int d = 0; d < drones_; ++d)
    if (!only_missing || !answered_[size_t(d)]) obs_w_->Write(obs_[size_t(d)]);
}

// Waits for this tick's action of every live drone. False on stop.
bool WorldNode::CollectActions() {
  std::fill(answered_.begin(), answered_.end(), 0);
  const auto t0 = Clock::now();
  // The observations are out: while the agents compute, draw the scenarios
  // the next resets will need (a placement's two BFS passes each, ~0.2 ms a
  // tick with B = 32 that would otherwise wait in the next step).
  if (!eval_) world_->PrefetchResets();
  auto last_send = t0, last_log = t0;
  for (;;) {
    while (act_r_->Take(&act_got_, 64) > 0) {
      for (const bus::ActionMsg& a : act_got_) {
        if (a.world_id != world_id_) continue;  // another world's agent
        if (a.drone_id >= drones_) {
          if (unknown_drone_++ == 0)
            Log("dropped an action of unknown drone " + std::to_string(a.drone_id) +
                " (further ones are counted)");
          continue;
        }
        if (a.tick < tick_) {
          ++stale_actions_;  // a re-sent answer to an earlier tick
          continue;
        }
        if (a.tick > tick_) {
          if (wrong_tick_++ == 0)
            Log("dropped an action of drone " + std::to_string(a.drone_id) + " for tick " +
                std::to_string(a.tick) + " (now " + std::to_string(tick_) +
                "; further ones are counted)");
          continue;
        }
        if (int(a.actions.size()) != envs_) {
          if (bad_shape_++ == 0)
            Log("dropped an action with " + std::to_string(a.actions.size()) +
                " entries (B = " + std::to_string(envs_) + "; further ones are counted)");
          continue;
        }
        for (int e = 0; e < envs_; ++e)
          actions_[size_t(e) * drones_ + a.drone_id] = a.actions[size_t(e)];
        answered_[size_t(a.drone_id)] = 1;
      }
    }
    if (!Drain() || stop_->stopped()) return false;
    const auto now = Clock::now();
    bool all = true;
    std::string waiting;
    for (int d = 0; d < drones_; ++d) {
      if (answered_[size_t(d)]) continue;
      const int32_t id = AgentId(world_id_, d);
      const bool alive = members_.Alive(MemberRole::kAgent, id, now);
      if (gone_[size_t(d)] && alive) {
        gone_[size_t(d)] = 0;
        Log("drone " + std::to_string(d) + ": its agent is back; waiting for its actions again");
        obs_w_->Write(obs_[size_t(d)]);
      } else if (!gone_[size_t(d)] && !alive) {
        gone_[size_t(d)] = 1;
        const bus::MemberMsg* m = members_.Last(MemberRole::kAgent, id);
        const std::string why =
            m != nullptr && m->state == MemberState::kLeaving
                ? " left"
                : " silent for " + std::to_string(members_.SilentMs(MemberRole::kAgent, id, now)) +
                      " ms (topology.member_timeout_ms " +
                      std::to_string(cfg_.topology().member_timeout_ms()) + ")";
        Log("drone " + std::to_string(d) + ": agent " + std::to_string(id) + why +
            ": its actions count as invalid, the drone crashes");
      }
      if (!gone_[size_t(d)]) {
        all = false;
        waiting += " " + std::to_string(d);
      }
    }
    if (all) {
      const int answered = int(std::count(answered_.begin(), answered_.end(), 1));
      if (answered > 0) break;
      // Nobody is left to act: stop if all our agents left cleanly (the
      // runtime is shutting down, even if its STOP did not reach us);
      // otherwise wait for one to come back instead of stepping crashes.
      bool all_left = true;
      for (int d = 0; d < drones_; ++d) {
        const bus::MemberMsg* m = members_.Last(MemberRole::kAgent, AgentId(world_id_, d));
        all_left &= m != nullptr && m->state == MemberState::kLeaving;
      }
      if (all_left) {
        Log("all agents of world " + std::to_string(world_id_) + " left; stopping");
        return false;
      }
    }
    if (now - last_send > std::chrono::seconds(2)) {
      last_send = now;
      Publish(/*only_missing=*/true);  // a volatile sample may be lost before matching
    }
    if (now - last_log > std::chrono::seconds(15)) {
      last_log = now;
      Log("tick " + std::to_string(tick_) + ": waiting " + std::to_string(int(Ms(now - t0))) +
          " ms " +
          (waiting.empty() ? std::string("for an agent to come back (all are gone)")
                           : "for drones" + waiting + " (alive, e.g. in a PPO update)") +
          "; observations matched by " + std::to_string(obs_w_->Matched()) +
          " readers, actions by " + std::to_string(act_r_->Matched()) + " writers");
    }
    bus_->WaitAny({act_r_.get(), member_r_.get(), control_->reader()},
                  std::chrono::milliseconds(100));
  }
  const double ms = Ms(Clock::now() - t0);
  (UpdateFollows(tick_) ? update_rtt_ : step_rtt_).Add(ms);
  for (int d = 0; d < drones_; ++d)
    if (!answered_[size_t(d)])
      for (int e = 0; e < envs_; ++e) actions_[size_t(e) * drones_ + d] = -1;  // invalid: crash
  return true;
}

}  // namespace uavloc::node
