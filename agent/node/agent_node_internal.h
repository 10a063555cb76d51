// The agent process's class, shared by its three source files (not an API:
// the contract is agent/node/agent_node.h). agent_node.cc sets it up and runs the
// loop; agent_node_tick.cc answers world ticks (observations, a restarted
// world, the map-delta exchange); agent_node_update.cc does an update's rounds
// with the trainer (gradients, weights, a resumed trainer).
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "agent/node/agent_node.h"
#include "agent/learned/drone_agent.h"
#include "common/nn/gradient_step.h"
#include "common/node/membership.h"

namespace uavloc::node {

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
    bus_ = bus::MakeBus(cfg_.topology().vendor(), cfg_.topology().domain_id(), name_);
    stop_->Attach(bus_.get());
    // Our drone's own partition: its certificate may publish nowhere else
    // (docs/security.md, "Per-drone permissions").
    const std::string own = bus::DronePartition(world_id_, drone_);
    action_w_ = bus_->Writer<bus::ActionMsg>(bus::Topic::kAction, own);
    delta_w_ = bus_->Writer<bus::MapDeltaMsg>(bus::Topic::kMapDelta, own);
    stats_w_ = bus_->Writer<bus::EpisodeStatsMsg>(bus::Topic::kEpisodeStats);
    obs_r_ = bus_->Reader<bus::ObservationMsg>(bus::Topic::kObservation);
    delta_r_ = bus_->Reader<bus::MapDeltaMsg>(bus::Topic::kMapDelta);
    member_r_ = bus_->Reader<bus::MemberMsg>(bus::Topic::kMember);
    control_ = std::make_unique<ControlWatch>(*bus_);
    if (train_) {
      grad_w_ = bus_->Writer<bus::GradientMsg>(bus::Topic::kGradient, own);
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
  ~AgentNode() {
    JoinGradientSend();
    stop_->Detach();
  }

  int Run();
  // Run() gave up on a participant still unmatched after 20 s (HandshakeLost): the
  // caller may build a new node, i.e. a new DDS participant, and run again.
  bool rejoin() const { return rejoin_; }

 private:
  bool HandshakeLost(Clock::time_point since) const;
  void Log(const std::string& m) const { node::Log(m); }
  void LoadCheckpoint();
  bool Drain();                     // false on STOP
  std::string NotReadyFor() const;  // what the first tick waits for; "" when ready
  Wait NextTick();
  Wait Exchange();
  Wait Update();
  void ApplyLatest();
  bool TrainerRestarted() const;
  Wait DropUpdate();  // a resumed trainer: the rollout goes, its weights are followed
  void DropRollout(int64_t version, const std::string& why);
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
  EpisodeBatch episodes_{world_id_, drone_};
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
  bool weights_displaced_ = false;  // a foreign sample took the weights slot (Drain)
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
  int64_t world_incarnation_ = -1;               // of the world whose ticks we answer
  int64_t world_member_incarnation_ = -1;        // of the world heartbeats we track
  int64_t trainer_incarnation_ = -1;             // of the weights agent_ runs
  std::vector<bus::MapDeltaMsg> future_deltas_;  // peers already on a newer world
  int64_t bad_incarnation_ = 0;  // observations not from the world we hear
  int64_t answers_resent_ = 0;   // actions sent again for a tick the world re-sent
  int64_t world_restarts_ = 0, trainer_restarts_ = 0, dropped_rollouts_ = 0;
  bool late_join_ = false;  // joined a running world: not a round member before its first gradient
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
  bool rejoin_ = false;
  double compute_ms_ = 0;
  int64_t rounds_ = 0;
  Latency round_trip_{4096};     // gradient written -> newer weights received
  Latency round_compute_{4096};  // one minibatch gradient
  Latency round_write_{4096};    // handing one gradient to the vendor (serialise, send)
  Latency local_step_{4096};     // TakeLocalStep: clip + Adam, the copies

  // topology.solo_local_step (agent_node_local.cc): the trainer's step, taken
  // here by a solo agent. Null: every round waits for the trainer's weights.
  enum class Got { kWeights, kStop, kDropped };
  Got AwaitWeightsNewerThan(int64_t version);  // re-sends grad_ while waiting
  void MaybeStartLocalStep();
  void TakeLocalStep();
  bool ConfirmLocalStep();  // false: the trainer's differ; adopted, local steps off
  std::unique_ptr<nn::GradientStep> local_;  // the trainer's clip + Adam, here
  std::vector<float> local_params_;
  bool local_decided_ = false;                 // MaybeStartLocalStep ran (with the first weights)
  bool local_pending_ = false;                 // agent_'s weights: a local step not yet confirmed
  int64_t local_steps_ = 0, local_waits_ = 0;  // steps taken; confirmations waited for
  std::vector<float> local_grad_;  // clipped in place by Apply; grad_ stays for re-sends
  bus::GradientMsg next_grad_;     // computed while grad_ may still be re-sent
  // A solo agent's gradient being written (Update): grad_ is read-only and
  // grad_w_ and round_write_ are this thread's until JoinGradientSend.
  std::thread grad_send_;
  void JoinGradientSend() {
    if (grad_send_.joinable()) grad_send_.join();
  }
};

}  // namespace uavloc::node
