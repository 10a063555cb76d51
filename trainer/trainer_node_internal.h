// The trainer process's class, shared by its two source files (not an API:
// the contract is trainer/trainer_node.h). trainer_node.cc sets it up, takes
// gradients and runs the round loop; trainer_node_update.cc closes rounds and
// updates (Adam step, weights out, metrics, checkpoints, evaluation) and ends
// the run. The update bookkeeping (metric names, the ~100-episode averages,
// the checkpoint and evaluation schedule) follows trainer/ppo_trainer.cc so
// DDS and in-process runs log alike.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "agent/view/drone_view.h"
#include "common/node/membership.h"
#include "trainer/evaluate.h"
#include "trainer/learner.h"
#include "trainer/round_aggregator.h"
#include "trainer/run_log.h"
#include "trainer/trainer_node.h"

namespace uavloc::node {

using bus::MemberRole;
using bus::MemberState;

inline double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

class TrainerNode {
 public:
  TrainerNode(const NodeOptions& opt, StopSignal* stop)
      : opt_(opt),
        cfg_(opt.config),
        name_(opt.name),
        learner_(cfg_, ObsDim(cfg_)),
        agg_(learner_.network().num_params()),
        members_(std::chrono::milliseconds(cfg_.topology().member_timeout_ms())),
        stop_(stop) {
    log_ = std::make_unique<RunLog>(cfg_, opt.resume);
    if (!opt.resume.empty()) Resume(opt.resume + "/checkpoint.pb");
    grad_.assign(size_t(learner_.network().num_params()), 0.f);
    const int64_t every_ckpt = cfg_.logging().checkpoint_every_env_steps();
    next_ckpt_ = every_ckpt > 0 ? (env_steps_ / every_ckpt + 1) * every_ckpt : INT64_MAX;
    if (opt.resume.empty()) next_eval_ = cfg_.eval().every_env_steps();  // 0 = never
    steps_at_update_ = env_steps_;
    if (cfg_.eval().every_env_steps() > 0) eval_scenarios_ = LoadEvalScenarios(cfg_);
    round_ = learner_.version();
    bus_ = bus::MakeBus(cfg_.topology().vendor(), cfg_.topology().domain_id(), name_);
    stop_->Attach(bus_.get());
    grad_r_ = bus_->Reader<bus::GradientMsg>(bus::Topic::kGradient);
    stats_r_ = bus_->Reader<bus::EpisodeStatsMsg>(bus::Topic::kEpisodeStats);
    member_r_ = bus_->Reader<bus::MemberMsg>(bus::Topic::kMember);
    control_ = std::make_unique<ControlWatch>(*bus_);
    control_w_ = bus_->Writer<bus::ControlMsg>(bus::Topic::kControl);
    weights_w_ = bus_->Writer<bus::PolicyWeightsMsg>(bus::Topic::kWeights);
    bus::MemberMsg self;
    self.role = MemberRole::kTrainer;
    self.id = 0;
    heartbeat_ = std::make_unique<Heartbeat>(
        *bus_, self, std::chrono::milliseconds(cfg_.topology().heartbeat_ms()));
  }
  ~TrainerNode() { stop_->Detach(); }

  int Run();

 private:
  void Log(const std::string& m) const { node::Log(m); }
  void Resume(const std::string& path);
  void SaveCheckpoint(const std::string& path) const;
  void PublishWeights();
  bool Drain();
  void TakeGradients();
  int Required(Clock::time_point now) const;
  bool Known(const bus::MemberMsg& m) const;
  void CloseRound(bool timed_out);
  // An agent that holds this round's weights but was not heard Running (yet).
  bool HasStraggler(Clock::time_point now) const;
  void EndUpdate();
  void Evaluate();
  bool EvaluateSuite(const std::string& suite, std::string* note);
  void Operate();  // carries out and acknowledges `uavloc ctl` checkpoint / eval
  void Finish(bool interrupted);

  const NodeOptions& opt_;
  proto::Config cfg_;
  std::string name_;
  Learner learner_;
  RoundAggregator agg_;
  Membership members_;
  StopSignal* stop_;
  std::unique_ptr<RunLog> log_;
  std::unique_ptr<bus::Bus> bus_;
  std::unique_ptr<bus::TopicReader<bus::GradientMsg>> grad_r_;
  std::unique_ptr<bus::TopicReader<bus::EpisodeStatsMsg>> stats_r_;
  std::unique_ptr<bus::TopicReader<bus::MemberMsg>> member_r_;
  std::unique_ptr<ControlWatch> control_;
  std::unique_ptr<bus::TopicWriter<bus::ControlMsg>> control_w_;
  std::unique_ptr<bus::TopicWriter<bus::PolicyWeightsMsg>> weights_w_;
  std::unique_ptr<Heartbeat> heartbeat_;

  std::vector<float> grad_;
  bus::PolicyWeightsMsg weights_;
  std::vector<bus::GradientMsg> grads_got_;
  std::vector<bus::EpisodeStatsMsg> stats_got_;
  std::vector<bus::MemberMsg> member_got_;
  std::vector<Scenario> eval_scenarios_;
  int64_t env_steps_ = 0, updates_ = 0, episodes_ = 0, round_ = 0;
  int64_t next_ckpt_ = INT64_MAX, next_eval_ = 0;
  int round_in_update_ = 0;
  bool round_open_ = false;  // a first gradient of the current round arrived
  bool quorum_seen_ = false;  // the round reached its quorum at quorum_at_
  std::vector<int32_t> last_round_agents_;  // whose gradients the last round averaged
  std::map<int32_t, Clock::time_point> gradient_at_;  // each agent's last accepted gradient
  Clock::time_point round_first_, quorum_at_, update_start_, last_wait_log_;
  // Per-update accumulators.
  double loss_[7] = {}, grad_norm_ = 0, round_ms_ = 0;
  double imitation_loss_sum_ = 0, agreement_sum_ = 0;  // label-weighted, over the rounds
  int64_t labelled_ = 0;
  int rounds_ = 0, timeouts_ = 0, agents_sum_ = 0;
  int64_t stale_at_update_ = 0, steps_at_update_ = 0;
  int ep_ = 0, ep_success_ = 0, ret_n_ = 0;
  double ep_length_ = 0, ret_sum_ = 0;
  RecentEpisodes recent_;  // the progress line's window
  double explained_variance_ = 0;
  Clock::time_point last_republish_, last_joining_check_;
  int64_t republished_ = 0;
  bool resumed_ = false;        // started from a checkpoint (--resume)
  bool first_round_ = true;     // no round closed yet by this process
};

}  // namespace uavloc::node
