// The world process (contract in world_node.h): setup, waiting for the
// agents, the tick loop; see world_node_step.cc and world_node_eval.cc.
#include <sstream>

#include "common/map/shortest_path.h"
#include "world/world_node_internal.h"

namespace uavloc::node {

bool WorldNode::Drain() {
  const auto now = Clock::now();
  while (member_r_->Take(&member_got_, 64) > 0)
    for (const bus::MemberMsg& m : member_got_) members_.Observe(m, now);
  return !control_->Poll();
}

bool WorldNode::WaitForAgents() {
  const auto t0 = Clock::now();
  auto last_log = t0;
  for (;;) {
    if (!Drain() || stop_->stopped()) return false;
    const auto now = Clock::now();
    std::string missing;
    rejoined_ = false;
    for (int d = 0; d < drones_; ++d) {
      const bus::MemberMsg* m = members_.Last(MemberRole::kAgent, AgentId(world_id_, d));
      const bool ready = m && members_.Alive(MemberRole::kAgent, AgentId(world_id_, d), now) &&
                         (m->state == MemberState::kReady || m->state == MemberState::kRunning);
      if (!ready) missing += " " + std::to_string(d);
      // An agent that is already running was stepping an earlier world with our id.
      rejoined_ |= ready && m->state == MemberState::kRunning;
    }
    // Each drone's own Action writer (its partition): another drone's extra
    // writer must not stand in for it (docs/security.md, per-drone permissions).
    bool matched = obs_w_->Matched() >= drones_;
    for (int d = 0; d < drones_ && matched; ++d)
      matched = act_r_->MatchedIn(bus::DronePartition(world_id_, d)) >= 1;
    if (missing.empty() && matched) {
      Log("all " + std::to_string(drones_) + " agents ready after " +
          std::to_string(int(Ms(now - t0))) + " ms; " + std::to_string(envs_) + " envs");
      return true;
    }
    TakeOperatorCommands();
    if (now - last_log > std::chrono::seconds(5)) {
      last_log = now;
      Log("waiting for agents of drones" +
          (missing.empty() ? std::string(" (matching)") : missing));
    }
    bus_->WaitAny({member_r_.get(), control_->reader()}, std::chrono::milliseconds(100));
  }
}

// Pause and resume (uavloc ctl), answered at once. The trainer's commands are
// not ours. Also taken while waiting for the agents: a world paused before
// they come holds before its first readings (an operator attaching a watcher
// first sees every step).
void WorldNode::TakeOperatorCommands() {
  bus::ControlMsg c;
  while (control_->Next(&c)) {
    if (c.command != bus::ControlCommand::kPause && c.command != bus::ControlCommand::kStart)
      continue;
    const bool pause = c.command == bus::ControlCommand::kPause;
    const std::string note = std::string(pause == paused_ ? "already " : "") +
                             (pause ? "paused before tick " : "running from tick ") +
                             std::to_string(started_ ? tick_ + 1 : 0);
    paused_ = pause;
    heartbeat_->SetPaused(paused_);
    Log("operator: " + note);
    heartbeat_->Ack(c.seq, true, note);
  }
}

// Between ticks (this tick's actions are in, the next readings not yet out):
// carries out pause / resume and holds while paused. Holding only drains
// inputs — heartbeats go on from their own thread, so nobody declares us or
// our agents gone, and the agents simply wait for the next tick (they have no
// tick timeout); the trainer's round timeout runs only once a round has a
// gradient, and every agent of a held world is mid-rollout or mid-update.
bool WorldNode::Operate() {
  heartbeat_->SetProgress(tick_);
  heartbeat_->SetDropped(unknown_drone_ + bad_shape_ + wrong_tick_);
  auto last_log = Clock::now();
  for (;;) {
    TakeOperatorCommands();
    if (!paused_) return true;
    if (!Drain() || stop_->stopped()) return false;
    if (Clock::now() - last_log > std::chrono::seconds(30)) {
      last_log = Clock::now();
      Log("paused at tick " + std::to_string(tick_) + " (uavloc ctl resume continues)");
    }
    bus_->WaitAny({member_r_.get(), control_->reader()}, std::chrono::milliseconds(200));
  }
}

int WorldNode::Run() {
  Log(std::string(eval_ ? "evaluation of " + opt_.eval_suite : "training") + " world " +
      std::to_string(world_id_) + ": " + std::to_string(envs_) + " envs x " +
      std::to_string(drones_) + " drones on " + bus::VendorName(bus_->vendor()) + " domain " +
      std::to_string(bus_->domain_id()));
  if (!WaitForAgents()) return 0;
  heartbeat_->SetState(MemberState::kRunning);
  world_->ResetAll();
  if (eval_) {
    results_.resize(size_t(envs_));
    recorded_.assign(size_t(envs_), 0);
    visited_.resize(size_t(envs_));
    revisits_.assign(size_t(envs_), 0);
    moves_.assign(size_t(envs_), 0);
    for (int e = 0; e < envs_; ++e) {
      const Scenario& s = scenarios_[size_t(e)];
      EpisodeResult& r = results_[size_t(e)];
      r.scenario = s.name;
      r.layout = s.layout;
      r.oracle = OracleSteps(s, drones_, cfg_.env().detection());
      visited_[size_t(e)].assign(size_t(s.grid.size()), 0);
      for (int d = 0; d < drones_; ++d)
        visited_[size_t(e)][size_t(s.grid.Index(world_->Current(e, d).position))] = 1;
    }
  }
  const auto t0 = Clock::now();
  FillObservations();
  if (!Operate()) return 0;  // held here if paused while waiting for the agents
  started_ = true;
  Publish(false);
  bool finished = false;
  while (!finished && CollectActions() && Operate()) {
    if (tick_ == 0)
      Log(std::string(rejoined_ ? "recovered: " : "") + "first tick answered " +
          std::to_string(MsSinceStart()) + " ms after start" +
          (rejoined_ ? " (the running agents reset their envs and follow this world)" : ""));
    world_->Step(actions_);
    ++tick_;
    if (eval_) {
      RecordEval();
      if (n_recorded_ == envs_) finished = true;
    }
    if (opt_.max_ticks > 0 && tick_ >= opt_.max_ticks) finished = true;
    FillObservations();
    if (!finished) Publish(false);
    // The episodes' statistics after the observations: the agents wait for
    // those, the trainer counts these by its update's end.
    for (const EpisodeSummary& s : world_->finished())
      episodes_.Add({s.env, s.episode, s.success, s.steps, s.crashes, 0.f});
    episodes_.SendIf(eval_ || UpdateFollows(tick_), *stats_w_);
  }
  episodes_.SendIf(true, *stats_w_);  // a run stopped mid-rollout
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::ostringstream o;
  o.precision(4);
  o << "stopped after " << tick_ << " ticks, " << tick_ * envs_ << " env steps in " << seconds
    << " s (" << (seconds > 0 ? double(tick_ * envs_) / seconds : 0.0)
    << " env steps/s); step round trip p50 " << step_rtt_.Percentile(0.5) << " ms p99 "
    << step_rtt_.Percentile(0.99) << " ms over " << step_rtt_.count() << " ticks";
  if (update_rtt_.count() > 0)
    o << "; update ticks p50 " << update_rtt_.Percentile(0.5) << " ms p99 "
      << update_rtt_.Percentile(0.99) << " ms";
  if (unknown_drone_ + bad_shape_ + wrong_tick_ > 0)
    o << "; dropped actions: " << unknown_drone_ << " unknown drone, " << bad_shape_
      << " bad size, " << wrong_tick_ << " future tick";
  Log(o.str());
  if (eval_ && n_recorded_ == envs_) {
    Report();
    // Until our agents have left, at most 5 s.
    StopAndLinger(
        *bus_, *control_w_, member_r_.get(), std::chrono::seconds(5), [&] { Drain(); },
        [&] {
          for (int d = 0; d < drones_; ++d)
            if (members_.Alive(MemberRole::kAgent, AgentId(world_id_, d), Clock::now()))
              return false;
          return true;
        });
  }
  heartbeat_.reset();
  LogPeakRss();
  return 0;
}

int RunWorldNode(const NodeOptions& options, StopSignal* stop) {
  WorldNode node(options, stop);
  return RunNodeWork("world", stop, [&] { return node.Run(); });
}

}  // namespace uavloc::node
