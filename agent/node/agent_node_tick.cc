// The agent process: answering world ticks — our drone's next observation,
// a restarted world, the map-delta exchange with the peers, episode statistics
// (class in agent_node_internal.h).
#include "agent/node/agent_node_internal.h"

namespace uavloc::node {

// Whether an observation later than the next tick may be followed (a late
// join or a rejoin) rather than dropped as a wrong tick. A fresh agent joins
// late only a world that has been running for a member timeout (one that
// starts with us publishes tick 0 as soon as it runs); a running agent only
// after it was silent for a member timeout (the world then went on without it).
bool AgentNode::GapAllowed() const {
  const auto now = Clock::now();
  const auto timeout = std::chrono::milliseconds(cfg_.topology().member_timeout_ms());
  if (agent_ && agent_->acted_tick() >= 0) return now - last_act_ > timeout;
  return world_running_since_ != Clock::time_point{} && now - world_running_since_ > timeout;
}

// A world that left cleanly ends the run for us; a silent one may be
// restarted (DESIGN §7): wait for it, saying so every 10 s.
void AgentNode::WorldStatus() {
  const auto now = Clock::now();
  const bus::MemberMsg* w = members_.Last(MemberRole::kWorld, world_id_);
  if (w == nullptr || members_.Alive(MemberRole::kWorld, world_id_, now)) return;
  if (w->state == MemberState::kLeaving) return;
  if (now - world_silent_log_ < std::chrono::seconds(10)) return;
  world_silent_log_ = now;
  Log("world " + std::to_string(world_id_) + " silent for " +
      std::to_string(members_.SilentMs(MemberRole::kWorld, world_id_, now)) +
      " ms: waiting for it to come back (a restarted world resets our envs)");
}

// A restarted world (a larger incarnation) starts its envs afresh: this
// drone's envs, LSTM states, replicas and the rollout in progress go, and the
// agent follows the new world from its tick 0 as a fresh agent would.
void AgentNode::FollowNewWorld(int64_t incarnation, int64_t tick) {
  ++world_restarts_;
  const bool rollout = train_ && agent_ && agent_->collecting();
  if (rollout) ++dropped_rollouts_;
  Log("world " + std::to_string(world_id_) + " restarted (its tick " + std::to_string(tick) +
      "): resetting envs, LSTM states and map replicas" +
      (rollout ? std::string("; the rollout in progress is dropped") : std::string()));
  world_incarnation_ = incarnation;
  if (train_) {
    auto fresh = std::make_unique<DroneAgent>(
        cfg_, world_id_, drone_, drones_, cfg_.topology().envs_per_world(), AgentMode::kTrain,
        cfg_.seed() + uint64_t(agent_id_) * 0x9E3779B97F4A7C15ULL + uint64_t(world_restarts_),
        cfg_.seed() * 7919 + 1 + uint64_t(world_restarts_));
    if (local_pending_) {  // our local step, not yet compared with the trainer's, carries over
      const nn::Network& net = agent_->network();
      fresh->SetWeights({net.params(), size_t(net.num_params())}, agent_->version(),
                        agent_->round(), agent_->weights_env_steps());
    }
    agent_ = std::move(fresh);
    if (!local_pending_) {
      trainer_incarnation_ = -1;  // ApplyLatest sets the current weights
      ApplyLatest();
    }
    agent_->SetWorldIncarnation(incarnation);
  } else {
    agent_.reset();  // re-created from the new world's first observation
  }
  late_join_ = false;  // every agent of the new world starts at its tick 0: in step
  heartbeat_->SetState(MemberState::kReady);  // not in rounds until it collects again
  std::vector<bus::MapDeltaMsg> early;
  early.swap(future_deltas_);
  for (const bus::MapDeltaMsg& d : early)
    if (d.incarnation == incarnation) OfferPeerDelta(d);
  StartRecovery(Clock::now(), "after the restarted world's first observation");
}

// Takes observations until one starts a tick of ours (then agent_ is in it).
Wait AgentNode::NextTick() {
  for (;;) {
    while (obs_next_ < obs_got_.size()) {
      const bus::ObservationMsg& m = obs_got_[obs_next_++];
      if (m.world_id != world_id_ || m.drone_id != drone_) continue;
      // Only the world process whose heartbeat we hear: a dead world's last
      // words, or a forged sample, are dropped (a world re-sends unanswered
      // observations every 2 s, so one that beat its first heartbeat here
      // costs at most that).
      if (m.incarnation != world_member_incarnation_) {
        if (bad_incarnation_++ == 0)
          Log("dropped an observation of world incarnation " + std::to_string(m.incarnation) +
              " (its heartbeat says " + std::to_string(world_member_incarnation_) +
              "; further ones are counted)");
        continue;
      }
      if (world_incarnation_ < 0) {
        world_incarnation_ = m.incarnation;
        if (agent_) agent_->SetWorldIncarnation(m.incarnation);
        late_join_ = m.tick != 0;
        if (late_join_)  // a restarted agent rejoining a running world
          StartRecovery(Clock::now() - std::chrono::milliseconds(MsSinceStart()),
                        "after start (joined world " + std::to_string(world_id_) + " at tick " +
                            std::to_string(m.tick) + ")");
      } else if (m.incarnation > world_incarnation_) {
        FollowNewWorld(m.incarnation, m.tick);
      }
      if (!agent_) {                         // execution: B is what the world runs
        if (m.tick != 0 && !GapAllowed()) {  // not the start of our world: a wrong tick
          if (bad_obs_++ == 0)
            Log("dropped an observation of tick " + std::to_string(m.tick) +
                " before tick 0 (further ones are counted)");
          continue;
        }
        agent_ = std::make_unique<DroneAgent>(
            cfg_, world_id_, drone_, drones_, int(m.reading.size()), AgentMode::kExecute,
            cfg_.seed(), cfg_.seed() * 7919 + uint64_t(agent_id_));
        agent_->SetWeights(ckpt_params_, ckpt_version_, 0, 0);
        agent_->SetWorldIncarnation(world_incarnation_);
        heartbeat_->SetVersion(ckpt_version_);
        for (const bus::MapDeltaMsg& d : early_deltas_) agent_->AddPeerDelta(d);
        early_deltas_.clear();
      }
      const TickStatus s = agent_->BeginTick(m, GapAllowed());
      if (s == TickStatus::kOk) return Wait::kOk;
      if (s == TickStatus::kDuplicate) {
        action_w_->Write(agent_->last_action());  // the world re-sent: our answer was lost
        if (answers_resent_++ % 50 == 0)
          Log("tick " + std::to_string(m.tick) + " re-sent by the world: answering again (" +
              std::to_string(answers_resent_) + " so far; action matched by " +
              std::to_string(action_w_->Matched()) + " readers)");
      } else if (s != TickStatus::kStale && bad_obs_++ == 0) {
        Log(std::string("dropped an observation of tick ") + std::to_string(m.tick) + ": " +
            TickStatusName(s) + " (further ones are counted)");
      }
    }
    obs_got_.clear();
    obs_next_ = 0;
    if (obs_r_->Take(&obs_got_, 16) > 0) continue;
    if (!Drain()) return Wait::kStop;
    WorldStatus();
    if (obs_r_->HasData()) continue;
    if (!WaitInputs(obs_r_.get(), std::chrono::milliseconds(500))) return Wait::kStop;
  }
}

Wait AgentNode::Exchange() {
  const auto timeout = std::chrono::milliseconds(cfg_.topology().member_timeout_ms());
  wait_for_.assign(size_t(drones_), 0);
  // The first tick of a late join: the peers sent that tick's deltas before
  // we were there to hear them, so there is nothing to wait for (their next
  // full sync fills the replica).
  const bool late_first_tick = agent_->acted_tick() < 0 && agent_->tick() > 0;
  while (agent_->exchanging()) {
    if (agent_->shares_map()) delta_w_->Write(agent_->outgoing());
    const auto deadline = late_first_tick ? Clock::now() : Clock::now() + timeout;
    for (;;) {
      if (!Drain()) return Wait::kStop;
      const auto now = Clock::now();
      for (int p = 0; p < drones_; ++p)
        wait_for_[size_t(p)] =
            p != drone_ && members_.Alive(MemberRole::kAgent, AgentId(world_id_, p), now);
      if (agent_->PeersReady(wait_for_)) break;
      if (now > deadline) {
        std::string missing;
        for (int p = 0; p < drones_; ++p)
          if (wait_for_[size_t(p)] && !agent_->PeerReady(p)) missing += " " + std::to_string(p);
        if (missed_deltas_++ % 100 == 0)
          Log("tick " + std::to_string(agent_->tick()) +
              ": proceeding without the MapDelta of drones" + missing +
              " (the CRDT and the periodic full sync repair the replica)");
        break;
      }
      if (!WaitInputs(delta_r_.get(), std::chrono::milliseconds(50))) return Wait::kStop;
    }
    agent_->CompleteExchange();
  }
  return Wait::kOk;
}

// Training: one sample per rollout, sent before its update (EpisodeBatch).
void AgentNode::PublishEpisodes() {
  for (const AgentEpisode& e : agent_->finished())
    episodes_.Add({e.env, e.episode, e.success, e.steps, e.crashed ? 1 : 0, e.episode_return});
  episodes_.SendIf(!train_ || agent_->rollout_ready(), *stats_w_);
}

}  // namespace uavloc::node
