// The agent process (contract in agent_node.h).
#include "agent/agent_node.h"

#include <Eigen/Core>
#include <sstream>
#include <stdexcept>

#include "agent/drone_agent.h"
#include "agent/learned_policy.h"
#include "agent/membership.h"
#include "common/config.h"

namespace uavloc::node {
namespace {

using bus::MemberRole;
using bus::MemberState;

enum class Wait { kOk, kStop };

class AgentNode {
 public:
  AgentNode(const NodeOptions& opt, StopSignal* stop)
      : opt_(opt),
        cfg_(opt.config),
        name_(opt.name),
        world_id_(opt.world_id),
        drone_(opt.drone),
        drones_(cfg_.topology().drones_per_world()),
        agent_id_(AgentId(opt.world_id, opt.drone)),
        train_(opt.checkpoint.empty()),
        members_(std::chrono::milliseconds(cfg_.topology().member_timeout_ms())),
        stop_(stop) {
    if (drone_ < 0 || drone_ >= drones_)
      throw std::invalid_argument("--drone " + std::to_string(drone_) + ": allowed 0.." +
                                  std::to_string(drones_ - 1) + " (topology.drones_per_world " +
                                  std::to_string(drones_) + ")");
    if (world_id_ < 0 || world_id_ >= bus::kMaxWorlds)
      throw std::invalid_argument("--world-id " + std::to_string(world_id_) + ": allowed 0..1023");
    if (!train_) LoadCheckpoint();
    Eigen::setNbThreads(cfg_.learner().threads());
    bus_ = bus::MakeBus(cfg_.topology().vendor(), cfg_.topology().domain_id(), name_);
    stop_->Attach(bus_.get());
    action_w_ = bus_->Writer<bus::ActionMsg>(bus::Topic::kAction);
    delta_w_ = bus_->Writer<bus::MapDeltaMsg>(bus::Topic::kMapDelta);
    stats_w_ = bus_->Writer<bus::EpisodeStatsMsg>(bus::Topic::kEpisodeStats);
    obs_r_ = bus_->Reader<bus::ObservationMsg>(bus::Topic::kObservation);
    delta_r_ = bus_->Reader<bus::MapDeltaMsg>(bus::Topic::kMapDelta);
    member_r_ = bus_->Reader<bus::MemberMsg>(bus::Topic::kMember);
    control_ = std::make_unique<ControlWatch>(*bus_);
    if (train_) {
      grad_w_ = bus_->Writer<bus::GradientMsg>(bus::Topic::kGradient);
      weights_r_ = bus_->Reader<bus::PolicyWeightsMsg>(bus::Topic::kWeights);
      // Action sampling and shuffles: PpoTrainer's rng_ for agent 0 of world 0.
      const uint64_t seed = cfg_.seed() + uint64_t(agent_id_) * 0x9E3779B97F4A7C15ULL;
      agent_ = std::make_unique<DroneAgent>(cfg_, world_id_, drone_, drones_,
                                            cfg_.topology().envs_per_world(), AgentMode::kTrain,
                                            seed, seed * 7919 + 1);
    }
    bus::MemberMsg self;
    self.role = MemberRole::kAgent;
    self.id = agent_id_;
    self.world_id = world_id_;
    self.drone_id = drone_;
    heartbeat_ = std::make_unique<Heartbeat>(
        *bus_, self, std::chrono::milliseconds(cfg_.topology().heartbeat_ms()));
  }
  ~AgentNode() { stop_->Detach(); }

  int Run();

 private:
  void Log(const std::string& m) const { node::Log(m); }
  void LoadCheckpoint();
  bool Drain();  // false on STOP
  bool Ready() const;
  Wait NextTick();
  Wait Exchange();
  Wait Update();
  void ApplyLatest();
  bool TrainerRestarted() const;
  Wait DropUpdate();
  void FollowNewWorld(int64_t incarnation, int64_t tick);
  void OfferPeerDelta(const bus::MapDeltaMsg& d);
  void WorldStatus();
  bool WaitInputs(const bus::ReaderBase* first, std::chrono::milliseconds timeout);
  bool GapAllowed() const;
  void PublishEpisodes();

  const NodeOptions& opt_;
  proto::Config cfg_;
  std::string name_;
  int world_id_, drone_, drones_;
  int32_t agent_id_;
  bool train_;
  Membership members_;
  StopSignal* stop_;
  std::unique_ptr<bus::Bus> bus_;
  std::unique_ptr<bus::TopicWriter<bus::ActionMsg>> action_w_;
  std::unique_ptr<bus::TopicWriter<bus::MapDeltaMsg>> delta_w_;
  std::unique_ptr<bus::TopicWriter<bus::EpisodeStatsMsg>> stats_w_;
  std::unique_ptr<bus::TopicWriter<bus::GradientMsg>> grad_w_;
  std::unique_ptr<bus::TopicReader<bus::ObservationMsg>> obs_r_;
  std::unique_ptr<bus::TopicReader<bus::MapDeltaMsg>> delta_r_;
  std::unique_ptr<bus::TopicReader<bus::PolicyWeightsMsg>> weights_r_;
  std::unique_ptr<bus::TopicReader<bus::MemberMsg>> member_r_;
  std::unique_ptr<ControlWatch> control_;
  std::unique_ptr<Heartbeat> heartbeat_;
  std::unique_ptr<DroneAgent> agent_;

  std::vector<float> ckpt_params_;  // execution: the checkpoint's weights
  int64_t ckpt_version_ = 0;
  bus::PolicyWeightsMsg latest_;  // newest weights received (training)
  bool have_latest_ = false;
  std::vector<bus::ObservationMsg> obs_got_;
  size_t obs_next_ = 0;
  std::vector<bus::MapDeltaMsg> delta_got_, early_deltas_;
  std::vector<bus::PolicyWeightsMsg> weights_got_;
  std::vector<bus::MemberMsg> member_got_;
  bus::GradientMsg grad_;
  std::vector<uint8_t> wait_for_;
  int64_t ticks_ = 0, missed_deltas_ = 0, resends_ = 0, bad_weights_ = 0, bad_obs_ = 0;
  int64_t bad_deltas_ = 0;
  // Crash-recovery (DESIGN §7): the incarnations this agent follows. A world
  // or trainer with a larger one is a restarted process: the agent resets its
  // envs for a new world, and drops its rollout for a resumed trainer.
  int64_t world_incarnation_ = -1;    // of the world whose ticks we answer
  int64_t world_member_incarnation_ = -1;  // of the world heartbeats we track
  int64_t trainer_incarnation_ = -1;  // of the weights agent_ runs
  std::vector<bus::MapDeltaMsg> future_deltas_;  // peers already on a newer world
  int64_t bad_incarnation_ = 0;
  int64_t answers_resent_ = 0;  // actions sent again for a tick the world re-sent  // observations not from the world we hear
  int64_t world_restarts_ = 0, trainer_restarts_ = 0, dropped_rollouts_ = 0;
  bool log_first_action_ = false;  // the next action ends a recovery: say how long it took
  Clock::time_point recover_since_{};
  std::string first_action_note_;  // "after <what started the recovery>"
  void StartRecovery(Clock::time_point since, std::string what) {
    log_first_action_ = true;
    recover_since_ = since;
    first_action_note_ = std::move(what);
  }
  Clock::time_point world_silent_log_{};
  Clock::time_point last_act_ = Clock::now();
  Clock::time_point world_running_since_{};  // first RUNNING heartbeat of our world
  double compute_ms_ = 0;
  int64_t rounds_ = 0;
  Latency round_wait_{4096};  // gradient computed + sent -> newer weights received
};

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
      if (m.incarnation > world_member_incarnation_) {  // a (re)started world process
        world_member_incarnation_ = m.incarnation;
        world_running_since_ = Clock::time_point{};
      }
      if (m.state == MemberState::kRunning && world_running_since_ == Clock::time_point{})
        world_running_since_ = now;
    }
  }
  while (weights_r_ && weights_r_->Take(&weights_got_, 4) > 0) {
    for (bus::PolicyWeightsMsg& w : weights_got_) {
      if (int64_t(w.params.size()) != agent_->network().num_params()) {
        if (bad_weights_++ == 0)
          Log("dropped PolicyWeights with " + std::to_string(w.params.size()) +
              " parameters (this "
              "network has " +
              std::to_string(agent_->network().num_params()) + ")");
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

bool AgentNode::Ready() const {
  if (train_ && !have_latest_) return false;
  if (obs_r_->Matched() < 1 || action_w_->Matched() < 1) return false;
  if (!cfg_.env().share_map() || drones_ <= 1) return true;
  if (delta_w_->Matched() < drones_ || delta_r_->Matched() < drones_) return false;
  // Exchange() waits only for the peers it has heard from, so a peer whose
  // first heartbeat is still in flight at tick 0 would have its first MapDelta
  // skipped (seen with Fast DDS under load: the replicas then differ from the
  // in-process run until the next full sync). Hear every peer first.
  const auto now = Clock::now();
  for (int p = 0; p < drones_; ++p)
    if (p != drone_ && !members_.Alive(MemberRole::kAgent, AgentId(world_id_, p), now)) return false;
  return true;
}

void AgentNode::ApplyLatest() {
  if (have_latest_ &&
      (latest_.incarnation != trainer_incarnation_ || latest_.version > agent_->version())) {
    agent_->SetWeights(latest_.params, latest_.version, latest_.round);
    trainer_incarnation_ = latest_.incarnation;
    heartbeat_->SetVersion(latest_.version);
  }
}

// Weights of a newer trainer process have arrived than the ones our rollout
// was collected with (checked only once we run weights: a first join is no restart).
bool AgentNode::TrainerRestarted() const {
  return have_latest_ && trainer_incarnation_ >= 0 && latest_.incarnation > trainer_incarnation_;
}

// A resumed trainer never acknowledges the versions after its checkpoint:
// the rollout (and any gradient of it) built on them is dropped, and the next
// rollout, at the next multiple of T — the same tick for every agent of the
// world, which steps in lockstep — uses the trainer's weights.
Wait AgentNode::DropUpdate() {
  ++trainer_restarts_;
  ++dropped_rollouts_;
  Log("trainer restarted (its weights are version " + std::to_string(latest_.version) +
      ", round " + std::to_string(latest_.round) + "): dropping the rollout of version " +
      std::to_string(agent_->version()) + " (" +
      std::to_string(int64_t(cfg_.learner().rollout_steps()) * agent_->envs()) +
      " env steps) and following it");
  agent_->FinishUpdate();
  ApplyLatest();
  StartRecovery(Clock::now(), "after the resumed trainer's weights arrived");
  return Wait::kOk;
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
    agent_ = std::make_unique<DroneAgent>(
        cfg_, world_id_, drone_, drones_, cfg_.topology().envs_per_world(), AgentMode::kTrain,
        cfg_.seed() + uint64_t(agent_id_) * 0x9E3779B97F4A7C15ULL + uint64_t(world_restarts_),
        cfg_.seed() * 7919 + 1 + uint64_t(world_restarts_));
    trainer_incarnation_ = -1;  // ApplyLatest sets the current weights
    ApplyLatest();
    agent_->SetWorldIncarnation(incarnation);
  } else {
    agent_.reset();  // re-created from the new world's first observation
  }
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
        if (m.tick != 0)  // a restarted agent rejoining a running world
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
        agent_->SetWeights(ckpt_params_, ckpt_version_, 0);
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
  while (agent_->exchanging()) {
    if (agent_->shares_map()) delta_w_->Write(agent_->outgoing());
    const auto deadline = Clock::now() + timeout;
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

Wait AgentNode::Update() {
  const auto resend = std::chrono::milliseconds(std::max(2000, 4 * cfg_.topology().heartbeat_ms()));
  for (int k = 0; k < agent_->rounds_per_update(); ++k) {
    if (TrainerRestarted()) return DropUpdate();
    ApplyLatest();
    const auto t0 = Clock::now();
    agent_->ComputeGradient(k, &grad_);
    ++rounds_;
    compute_ms_ += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    grad_.agent_id = agent_id_;
    grad_.world_id = world_id_;
    grad_.drone_id = drone_;
    grad_.policy_version = agent_->version();
    grad_.trainer_incarnation = trainer_incarnation_;
    grad_.round = agent_->round();
    grad_w_->Write(grad_);
    auto sent = Clock::now();
    bool trainer_logged = false;
    for (;;) {
      if (!Drain()) return Wait::kStop;
      if (TrainerRestarted()) return DropUpdate();
      if (have_latest_ && latest_.version > grad_.policy_version) break;
      const auto now = Clock::now();
      if (now - sent > resend) {  // a lost gradient must not stall the round
        grad_w_->Write(grad_);
        sent = now;
        ++resends_;
      }
      if (!trainer_logged && members_.Seen(MemberRole::kTrainer, 0) &&
          !members_.Alive(MemberRole::kTrainer, 0, now)) {
        trainer_logged = true;
        Log("the trainer's heartbeats stopped; waiting for PolicyWeights of version " +
            std::to_string(grad_.policy_version + 1));
      }
      if (!WaitInputs(weights_r_.get(), std::chrono::milliseconds(200))) return Wait::kStop;
    }
    round_wait_.Add(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  ApplyLatest();
  agent_->FinishUpdate();
  return Wait::kOk;
}

void AgentNode::PublishEpisodes() {
  bus::EpisodeStatsMsg st;
  st.world_id = world_id_;
  st.drone_id = drone_;
  for (const AgentEpisode& e : agent_->finished()) {
    st.env = e.env;
    st.episode = e.episode;
    st.success = e.success;
    st.steps = e.steps;
    st.crashes = e.crashed ? 1 : 0;
    st.episode_return = e.episode_return;
    stats_w_->Write(st);
  }
}

int AgentNode::Run() {
  Log(std::string(train_ ? "training" : "executing " + opt_.checkpoint) + ": agent " +
      std::to_string(agent_id_) + " = world " + std::to_string(world_id_) + " drone " +
      std::to_string(drone_) + " of " + std::to_string(drones_) + " on " +
      bus::VendorName(bus_->vendor()) + " domain " + std::to_string(bus_->domain_id()));
  int code = 0;
  auto last_log = Clock::now();
  for (;;) {
    if (!Drain()) {
      LogPeakRss();
      return 0;
    }
    if (Ready()) break;
    if (Clock::now() - last_log > std::chrono::seconds(5)) {
      last_log = Clock::now();
      Log(train_ && !have_latest_ ? "waiting for the trainer's PolicyWeights"
                                  : "waiting for matching");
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
    if (log_first_action_) {
      log_first_action_ = false;
      const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(last_act_ - recover_since_);
      Log("recovered: first action " + std::to_string(ms.count()) + " ms " + first_action_note_);
    }
    compute_ms_ += std::chrono::duration<double, std::milli>(Clock::now() - t1).count();
    ++ticks_;
    if (!train_ || agent_->collecting()) heartbeat_->SetState(MemberState::kRunning);
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::ostringstream o;
  o.precision(4);
  o << "stopped after " << ticks_ << " ticks in " << s << " s; policy + gradient compute "
    << compute_ms_ / 1000 << " s; policy version " << (agent_ ? agent_->version() : -1);
  if (agent_ && agent_->dropped_deltas() > 0)
    o << "; peer deltas dropped " << agent_->dropped_deltas();
  if (missed_deltas_ > 0) o << "; ticks without a peer's delta " << missed_deltas_;
  if (bad_obs_ + bad_incarnation_ + bad_weights_ + bad_deltas_ > 0)
    o << "; dropped " << bad_obs_ + bad_incarnation_ << " observations, " << bad_weights_ << " weights, "
      << bad_deltas_ << " deltas";
  if (rounds_ > 0)
    o << "; " << rounds_ << " rounds, gradient to new weights p50 " << round_wait_.Percentile(0.5)
      << " ms p99 " << round_wait_.Percentile(0.99) << " ms";
  if (resends_ > 0) o << "; gradients re-sent " << resends_;
  if (world_restarts_ + trainer_restarts_ > 0)
    o << "; followed " << world_restarts_ << " world and " << trainer_restarts_
      << " trainer restarts, rollouts dropped " << dropped_rollouts_;
  Log(o.str());
  heartbeat_.reset();
  LogPeakRss();
  return code;
}

}  // namespace

int RunAgentNode(const NodeOptions& options, StopSignal* stop) {
  AgentNode node(options, stop);
  return node.Run();
}

}  // namespace uavloc::node
