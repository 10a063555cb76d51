// The agent process (contract in agent_node.h): setup, inputs and the main
// loop; ticks in agent_node_tick.cc, update rounds in agent_node_update.cc.
#include <Eigen/Core>
#include <sstream>
#include <stdexcept>

#include "agent/node/agent_node_internal.h"
#include "agent/learned/learned_policy.h"
#include "common/config.h"

namespace uavloc::node {

void AgentNode::LoadCheckpoint() {
  proto::PolicyPb meta;
  const nn::Network net = LoadPolicyNetwork(opt_.checkpoint, &meta);
  // The checkpoint fixes the architecture; its input width decides whether the
  // 4 neighbour flags (forced on with several drones) and the coverage and belief
  // inputs are observed.
  *cfg_.mutable_learner() = meta.config().learner();
  const int dim = net.config().obs_dim;
  const InputGroups inputs = InputGroupsOfWidth(dim);
  cfg_.mutable_env()->set_coverage_inputs(inputs.coverage);
  cfg_.mutable_env()->set_belief_inputs(inputs.belief);
  cfg_.mutable_env()->set_score_inputs(inputs.scores);
  cfg_.mutable_env()->set_crop_inputs(inputs.crop);
  if (inputs.neighbour) cfg_.mutable_env()->set_neighbour_inputs(true);
  const int observed = ObsDim(cfg_);
  if (observed != dim)
    throw std::invalid_argument(opt_.checkpoint + ": the policy takes " + std::to_string(dim) +
                                " inputs, but " + std::to_string(drones_) + " drones observe " +
                                std::to_string(observed));
  ckpt_params_.assign(net.params(), net.params() + net.num_params());
  ckpt_version_ = meta.version();
}

bool AgentNode::Drain() {
  const auto now = Clock::now();
  while (member_r_->Take(&member_got_, 64) > 0) {
    for (const bus::MemberMsg& m : member_got_) {
      members_.Observe(m, now);
      if (m.role != MemberRole::kWorld || m.id != world_id_ ||
          m.incarnation < world_member_incarnation_)
        continue;
      const bool first_word = m.incarnation > world_member_incarnation_;
      if (first_word) {  // a (re)started world process
        world_member_incarnation_ = m.incarnation;
        world_running_since_ = Clock::time_point{};
      }
      if (m.state == MemberState::kRunning && world_running_since_ == Clock::time_point{}) {
        // A world runs only once every agent of it was ready: running at its
        // first word means it runs without us (we are a restarted agent), so
        // its next tick may be followed at once; otherwise it started with
        // us, and a gap is allowed only after a member timeout (GapAllowed).
        world_running_since_ =
            first_word ? now - std::chrono::milliseconds(cfg_.topology().member_timeout_ms() + 1)
                       : now;
      }
    }
  }
  while (weights_r_ && weights_r_->Take(&weights_got_, 4) > 0) {
    for (bus::PolicyWeightsMsg& w : weights_got_) {
      if (int64_t(w.params.size()) != agent_->network().num_params()) {
        if (bad_weights_++ == 0)
          Log("dropped PolicyWeights with " + std::to_string(w.params.size()) +
              " parameters (this network has " + std::to_string(agent_->network().num_params()) +
              "; further ones are counted, and each one re-sends a pending gradient)");
        // The topic is keyless with depth 1: this sample may have displaced the
        // trainer's. Update() asks again at once instead of after a timeout.
        weights_displaced_ = true;
        continue;
      }
      // A larger trainer incarnation wins over any version: a resumed trainer
      // is the truth even when its checkpoint is older than our weights.
      if (!have_latest_ || w.incarnation > latest_.incarnation ||
          (w.incarnation == latest_.incarnation && w.version > latest_.version)) {
        std::swap(latest_, w);
        have_latest_ = true;
      }
    }
  }
  while (delta_r_->Take(&delta_got_, 64) > 0) {
    for (const bus::MapDeltaMsg& d : delta_got_) {
      if (d.world_id != world_id_ || d.drone_id == drone_) continue;
      if (world_incarnation_ >= 0 && d.incarnation < world_incarnation_) continue;  // old world
      if (world_incarnation_ >= 0 && d.incarnation > world_incarnation_) {
        // The peer already follows a restarted world we have not heard from yet.
        if (future_deltas_.size() < 64) future_deltas_.push_back(d);
        continue;
      }
      OfferPeerDelta(d);
    }
  }
  return !control_->Poll() && !stop_->stopped();
}

void AgentNode::OfferPeerDelta(const bus::MapDeltaMsg& d) {
  if (agent_) {
    if (!agent_->AddPeerDelta(d) && bad_deltas_++ == 0)
      Log("dropped a MapDelta of unknown drone " + std::to_string(d.drone_id) +
          " (further ones are counted)");
  } else if (early_deltas_.size() < 64) {
    early_deltas_.push_back(d);  // execution: before the first observation sized the agent
  }
}

// Fast DDS 2.9 with DDS Security can lose a participant's authentication
// handshakes, or some of its secure endpoints' discovery, at start and never
// retry them (seen in two of nine full suite runs on a loaded machine: the
// agent heard neither trainer nor world for minutes; and once with every
// heartbeat and the weights in but the observations or actions never
// matched). A secure Fast DDS agent that is still not matched 20 s after
// start (Run calls this only while NotReadyFor() names something) starts
// over with a new participant, i.e. new handshakes and discovery.
bool AgentNode::HandshakeLost(Clock::time_point since) const {
  if (!cfg_.security().enabled() || bus_->vendor() != proto::FASTDDS) return false;
  return Clock::now() - since >= std::chrono::seconds(20);
}

// What the agent still waits for before its first tick ("" once ready).
std::string AgentNode::NotReadyFor() const {
  if (train_ && !have_latest_) return "the trainer's PolicyWeights";
  if (obs_r_->Matched() < 1) return "its world's Observation writer";
  if (action_w_->Matched() < 1) return "its world's Action reader";
  if (!cfg_.env().share_map() || drones_ <= 1) return "";
  if (delta_w_->Matched() < drones_ || delta_r_->Matched() < drones_)
    return "the MapDelta endpoints of its " + std::to_string(drones_ - 1) + " peers (matched " +
           std::to_string(std::min(delta_w_->Matched(), delta_r_->Matched())) + " of " +
           std::to_string(drones_) + ", itself included)";
  // Exchange() waits only for the peers it has heard from, so a peer whose
  // first heartbeat is still in flight at tick 0 would have its first MapDelta
  // skipped (seen with Fast DDS under load: the replicas then differ from the
  // in-process run until the next full sync). Hear every peer first.
  const auto now = Clock::now();
  for (int p = 0; p < drones_; ++p)
    if (p != drone_ && !members_.Alive(MemberRole::kAgent, AgentId(world_id_, p), now))
      return "the heartbeat of drone " + std::to_string(p) + "'s agent";
  return "";
}

// Blocks until `first` or any input Drain() consumes has data: deltas,
// members, control and (training) weights — the weights topic is keyless with
// depth 1, so a sample must be taken before another writer's replaces it.
// False once the bus is woken (shutdown).
bool AgentNode::WaitInputs(const bus::ReaderBase* first, std::chrono::milliseconds timeout) {
  const bool any =
      weights_r_
          ? bus_->WaitAny(
                {first, delta_r_.get(), weights_r_.get(), member_r_.get(), control_->reader()},
                timeout)
          : bus_->WaitAny({first, delta_r_.get(), member_r_.get(), control_->reader()}, timeout);
  return any || !bus_->woken();
}

int AgentNode::Run() {
  Log(std::string(train_ ? "training" : "executing " + opt_.checkpoint) + ": agent " +
      std::to_string(agent_id_) + " = world " + std::to_string(world_id_) + " drone " +
      std::to_string(drone_) + " of " + std::to_string(drones_) + " on " +
      bus::VendorName(bus_->vendor()) + " domain " + std::to_string(bus_->domain_id()));
  int code = 0;
  auto last_log = Clock::now();
  const auto t_start = last_log;
  for (;;) {
    if (!Drain()) {
      LogPeakRss();
      return 0;
    }
    const std::string waiting_for = NotReadyFor();
    if (waiting_for.empty()) break;
    if (HandshakeLost(t_start)) {
      rejoin_ = true;
      return 0;
    }
    if (Clock::now() - last_log > std::chrono::seconds(5)) {
      last_log = Clock::now();
      Log("waiting for " + waiting_for);
    }
    WaitInputs(member_r_.get(), std::chrono::milliseconds(50));
  }
  if (train_) ApplyLatest();
  heartbeat_->SetState(MemberState::kReady);
  const auto t0 = Clock::now();
  for (;;) {
    Wait w = NextTick();
    if (w == Wait::kOk) w = Exchange();
    if (w == Wait::kOk) {
      PublishEpisodes();
      if (agent_->rollout_ready()) w = Update();
    }
    if (w != Wait::kOk) break;
    // Weights change only between rollouts (a late joiner's first aligned tick).
    if (train_ && agent_->tick() % cfg_.learner().rollout_steps() == 0) ApplyLatest();
    const auto t1 = Clock::now();
    action_w_->Write(agent_->Act());
    last_act_ = Clock::now();
    // The world steps and the next observation travels (~0.2-0.4 ms on
    // loopback): meanwhile the bulk of the next policy step.
    agent_->PrepareNextAct();
    if (log_first_action_) {
      log_first_action_ = false;
      const auto ms =
          std::chrono::duration_cast<std::chrono::milliseconds>(last_act_ - recover_since_);
      Log("recovered: first action " + std::to_string(ms.count()) + " ms " + first_action_note_);
    }
    compute_ms_ += std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
    ++ticks_;
    heartbeat_->SetProgress(ticks_);
    heartbeat_->SetDropped(bad_obs_ + bad_incarnation_ + bad_weights_ + bad_deltas_ +
                           (agent_ ? agent_->dropped_deltas() : 0));
    // A late joiner is no round member until its first gradient: it may start
    // collecting at the very tick its peers stop for an update, and a trainer
    // waiting for it would wait for a rollout its world cannot step.
    if (!train_ || (agent_->collecting() && !late_join_))
      heartbeat_->SetState(MemberState::kRunning);
  }
  JoinGradientSend();  // its figures go into the line below
  episodes_.SendIf(true, *stats_w_);  // a run stopped mid-rollout
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::ostringstream o;
  o.precision(4);
  o << "stopped after " << ticks_ << " ticks in " << s << " s; policy + gradient compute "
    << compute_ms_ / 1000 << " s; policy version " << (agent_ ? agent_->version() : -1);
  if (agent_ && agent_->dropped_deltas() > 0)
    o << "; peer deltas dropped " << agent_->dropped_deltas();
  if (missed_deltas_ > 0) o << "; ticks without a peer's delta " << missed_deltas_;
  if (bad_obs_ + bad_incarnation_ + bad_weights_ + bad_deltas_ > 0)
    o << "; dropped " << bad_obs_ + bad_incarnation_ << " observations, " << bad_weights_
      << " weights, " << bad_deltas_ << " deltas";
  if (rounds_ > 0)
    o << "; " << rounds_ << " rounds: gradient p50 " << round_compute_.Percentile(0.5)
      << " ms, write p50 " << round_write_.Percentile(0.5) << " ms";
  if (round_trip_.count() > 0)  // a solo agent with local steps never waits a round trip
    o << ", round trip (gradient written -> weights in) p50 " << round_trip_.Percentile(0.5)
      << " ms p99 " << round_trip_.Percentile(0.99) << " ms";
  if (local_steps_ > 0)
    o << "; solo local steps " << local_steps_ << " (p50 " << local_step_.Percentile(0.5)
      << " ms; the trainer's weights not yet in when needed: " << local_waits_ << ")";
  if (resends_ > 0) o << "; gradients re-sent " << resends_;
  if (world_restarts_ + trainer_restarts_ > 0)
    o << "; followed " << world_restarts_ << " world and " << trainer_restarts_
      << " trainer restarts, rollouts dropped " << dropped_rollouts_;
  Log(o.str());
  heartbeat_.reset();
  LogPeakRss();
  return code;
}

int RunAgentNode(const NodeOptions& options, StopSignal* stop) {
  for (int attempt = 1;; ++attempt) {
    auto node = std::make_unique<AgentNode>(options, stop);
    // Finished() only once the node is really done (not before a start-over).
    const int code = RunNodeWork("agent", nullptr, [&] { return node->Run(); });
    if (node->rejoin()) {
      Log("not matched with its world, peers and trainer within 20 s on a secure Fast DDS "
          "domain (Fast DDS 2.9 can lose an authentication handshake or a secure endpoint's "
          "discovery and never retry it): starting over with a new participant (attempt " +
          std::to_string(attempt + 1) + ")");
      continue;
    }
    if (stop) stop->Finished(code);  // the node's DDS entities are destroyed next
    return code;
  }
}

}  // namespace uavloc::node
