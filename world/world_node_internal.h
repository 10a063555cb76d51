// The world process's class, shared by its three source files (not an API:
// the contract is world/world_node.h). world_node.cc sets it up, waits for the
// agents and runs the loop; world_node_step.cc publishes readings and collects
// each tick's actions; world_node_eval.cc is the decentralized evaluation
// (scenarios, per-episode results, the report).
#pragma once

#include <chrono>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "common/report/eval_report.h"
#include "common/node/membership.h"
#include "world/vec_world.h"
#include "world/world_node.h"

namespace uavloc::node {

using bus::MemberRole;
using bus::MemberState;

// trainer/evaluate.cc seeds env e's generator kEvalSeed + e; VecWorld seeds
// env e seed + e, so passing this seed gives evaluation the same streams.
constexpr uint64_t kEvalSeed = 0x5eed0e7a1ULL;

// Env e replays scenario e (evaluation: one env per scenario).
class FixedSource final : public ScenarioSource {
 public:
  explicit FixedSource(const std::vector<Scenario>* scenarios) : scenarios_(scenarios) {}
  const Scenario& Next(int env, int, std::mt19937_64&) override {
    return (*scenarios_)[size_t(env)];
  }

 private:
  const std::vector<Scenario>* scenarios_;
};

inline double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

class WorldNode {
 public:
  WorldNode(const NodeOptions& opt, StopSignal* stop)
      : opt_(opt),
        cfg_(opt.config),
        name_(opt.name),
        world_id_(opt.world_id),
        drones_(cfg_.topology().drones_per_world()),
        eval_(!opt.eval_suite.empty()),
        members_(std::chrono::milliseconds(cfg_.topology().member_timeout_ms())),
        stop_(stop) {
    if (eval_) LoadEvalScenarios();
    envs_ = eval_ ? int(scenarios_.size()) : cfg_.topology().envs_per_world();
    if (eval_) {
      world_ = std::make_unique<VecWorld>(cfg_.env(), envs_, drones_, kEvalSeed,
                                          std::make_unique<FixedSource>(&scenarios_));
    } else {
      // PpoTrainer::StartSegment, segment 0; further worlds get their own stream.
      const uint64_t seed =
          cfg_.seed() * 1000003ULL + 17 + uint64_t(world_id_) * 0x9E3779B97F4A7C15ULL;
      world_ = std::make_unique<VecWorld>(cfg_.env(), envs_, drones_, seed,
                                          MakeTrainSource(cfg_.env(), seed));
    }
    bus_ = bus::MakeBus(cfg_.topology().vendor(), cfg_.topology().domain_id(), name_);
    stop_->Attach(bus_.get());
    obs_w_ = bus_->Writer<bus::ObservationMsg>(bus::Topic::kObservation);
    stats_w_ = bus_->Writer<bus::EpisodeStatsMsg>(bus::Topic::kEpisodeStats);
    act_r_ = bus_->Reader<bus::ActionMsg>(bus::Topic::kAction);
    member_r_ = bus_->Reader<bus::MemberMsg>(bus::Topic::kMember);
    control_ = std::make_unique<ControlWatch>(*bus_);
    if (eval_) control_w_ = bus_->Writer<bus::ControlMsg>(bus::Topic::kControl);
    bus::MemberMsg self;
    self.role = MemberRole::kWorld;
    self.id = world_id_;
    self.world_id = world_id_;
    heartbeat_ = std::make_unique<Heartbeat>(
        *bus_, self, std::chrono::milliseconds(cfg_.topology().heartbeat_ms()));
    obs_.resize(size_t(drones_));
    for (int d = 0; d < drones_; ++d) {
      obs_[size_t(d)].world_id = world_id_;
      obs_[size_t(d)].drone_id = d;
      obs_[size_t(d)].incarnation = Incarnation();
      obs_[size_t(d)].reading.resize(size_t(envs_));
    }
    actions_.assign(size_t(envs_) * drones_, 0);
    answered_.assign(size_t(drones_), 0);
    gone_.assign(size_t(drones_), 0);
  }
  ~WorldNode() { stop_->Detach(); }

  int Run();

 private:
  void LoadEvalScenarios();
  void Log(const std::string& m) const { node::Log(m); }
  bool Drain();  // false on STOP
  bool WaitForAgents();
  bool CollectActions();
  // Training: the agents' PPO update follows the observations of `tick` (a
  // rollout ends there), so its actions come late and its statistics go out.
  bool UpdateFollows(int64_t tick) const {
    return !eval_ && tick > 0 && tick % cfg_.learner().rollout_steps() == 0;
  }
  bool Operate();  // `uavloc ctl pause | resume`; false on STOP
  void TakeOperatorCommands();
  void Publish(bool only_missing);
  void FillObservations();
  void RecordEval();
  void Report();

  const NodeOptions& opt_;
  proto::Config cfg_;
  std::string name_;
  int world_id_, drones_, envs_ = 0;
  bool eval_;
  std::vector<Scenario> scenarios_;
  std::unique_ptr<VecWorld> world_;
  std::unique_ptr<bus::Bus> bus_;
  std::unique_ptr<bus::TopicWriter<bus::ObservationMsg>> obs_w_;
  std::unique_ptr<bus::TopicWriter<bus::EpisodeStatsMsg>> stats_w_;
  EpisodeBatch episodes_{world_id_, -1};
  std::unique_ptr<bus::TopicReader<bus::ActionMsg>> act_r_;
  std::unique_ptr<bus::TopicReader<bus::MemberMsg>> member_r_;
  std::unique_ptr<ControlWatch> control_;
  std::unique_ptr<bus::TopicWriter<bus::ControlMsg>> control_w_;  // evaluation: STOP at the end
  std::unique_ptr<Heartbeat> heartbeat_;
  Membership members_;
  StopSignal* stop_;

  int64_t tick_ = 0;
  bool paused_ = false;  // held between ticks by COMMAND_PAUSE until COMMAND_START
  bool started_ = false;  // tick 0's readings are out
  bool rejoined_ = false;  // the agents were running when we started: we are a restart
  std::vector<bus::ObservationMsg> obs_;
  std::vector<bus::ActionMsg> act_got_;
  std::vector<bus::MemberMsg> member_got_;
  std::vector<int> actions_;
  std::vector<uint8_t> answered_, gone_;
  int64_t unknown_drone_ = 0, bad_shape_ = 0, stale_actions_ = 0, wrong_tick_ = 0;
  Latency step_rtt_, update_rtt_;
  // Evaluation: each env's first episode.
  std::vector<EpisodeResult> results_;
  std::vector<uint8_t> recorded_;
  std::vector<std::vector<uint8_t>> visited_;
  std::vector<int64_t> revisits_, moves_;
  int n_recorded_ = 0;
};

}  // namespace uavloc::node
