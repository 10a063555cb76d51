// The trainer process (contract in trainer_node.h). The update bookkeeping
// (metrics names, the ~100-episode averages, checkpoint and evaluation
// schedule) follows trainer/ppo_trainer.cc so DDS and in-process runs log alike.
#include "trainer/trainer_node.h"

#include <Eigen/Core>
#include <cmath>
#include <set>
#include <sstream>

#include "agent/drone_view.h"
#include "agent/learned_policy.h"
#include "agent/membership.h"
#include "common/config.h"
#include "common/proto_io.h"
#include "trainer/evaluate.h"
#include "trainer/learner.h"
#include "trainer/round_aggregator.h"
#include "trainer/run_log.h"
#include "world/suites.h"

namespace uavloc::node {
namespace {

using bus::MemberRole;
using bus::MemberState;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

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
    Eigen::setNbThreads(cfg_.learner().threads());
    log_ = std::make_unique<RunLog>(cfg_, opt.resume);
    if (!opt.resume.empty()) Resume(opt.resume + "/checkpoint.pb");
    grad_.assign(size_t(learner_.network().num_params()), 0.f);
    const int64_t every_ckpt = cfg_.logging().checkpoint_every_env_steps();
    next_ckpt_ = every_ckpt > 0 ? (env_steps_ / every_ckpt + 1) * every_ckpt : INT64_MAX;
    if (opt.resume.empty()) next_eval_ = cfg_.eval().every_env_steps();  // 0 = never
    steps_at_update_ = env_steps_;
    if (cfg_.eval().every_env_steps() > 0) {
      eval_scenarios_ = LoadSuite(cfg_.eval().suite());
      if (cfg_.eval().max_scenarios() > 0 &&
          int(eval_scenarios_.size()) > cfg_.eval().max_scenarios())
        eval_scenarios_.resize(size_t(cfg_.eval().max_scenarios()));
    }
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
  void EndUpdate();
  void Evaluate();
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
  Clock::time_point round_first_, update_start_, last_wait_log_;
  // Per-update accumulators.
  double loss_[6] = {}, grad_norm_ = 0, round_ms_ = 0;
  int rounds_ = 0, timeouts_ = 0, agents_sum_ = 0;
  int64_t stale_at_update_ = 0, steps_at_update_ = 0;
  int ep_ = 0, ep_success_ = 0, ret_n_ = 0;
  double ep_length_ = 0, ret_sum_ = 0, recent_success_ = 0, recent_return_ = 0;
  double explained_variance_ = 0;
  Clock::time_point last_republish_, last_joining_check_;
  int64_t republished_ = 0;
  bool resumed_ = false;        // started from a checkpoint (--resume)
  bool first_round_ = true;     // no round closed yet by this process
};

void TrainerNode::Resume(const std::string& path) {
  const Learner::Counters c = learner_.Resume(path);
  env_steps_ = c.env_steps, updates_ = c.updates, episodes_ = c.episodes, next_eval_ = c.next_eval;
  resumed_ = true;
  Log("resumed from " + path + " at version " + std::to_string(learner_.version()) + ", " +
      std::to_string(env_steps_) + " env steps; agents drop work on later versions");
}

void TrainerNode::SaveCheckpoint(const std::string& path) const {
  proto::Checkpoint ckpt;
  learner_.Save(&ckpt, {env_steps_, updates_, episodes_, next_eval_});
  WriteProtoAtomic(path, ckpt);
}

void TrainerNode::PublishWeights() {
  weights_.version = learner_.version();
  weights_.round = round_;
  weights_.env_steps = env_steps_;
  weights_.incarnation = Incarnation();
  const nn::Network& net = learner_.network();
  weights_.params.assign(net.params(), net.params() + net.num_params());
  weights_w_->Write(weights_);
  heartbeat_->SetVersion(weights_.version);
}

bool TrainerNode::Drain() {
  const auto now = Clock::now();
  while (member_r_->Take(&member_got_, 64) > 0)
    for (const bus::MemberMsg& m : member_got_) members_.Observe(m, now);
  while (stats_r_->Take(&stats_got_, 256) > 0) {
    for (const bus::EpisodeStatsMsg& s : stats_got_) {
      if (s.drone_id < 0) {  // a world's swarm summary
        ++ep_;
        ep_success_ += s.success;
        ep_length_ += s.steps;
      } else {
        ++ret_n_;
        ret_sum_ += s.episode_return;
      }
    }
  }
  return !control_->Poll() && !stop_->stopped();
}

void TrainerNode::TakeGradients() {
  while (grad_r_->Take(&grads_got_, 8) > 0) {
    for (const bus::GradientMsg& g : grads_got_) {
      const OfferResult r = agg_.Offer(g);
      // An answer to an older version means that agent missed our latest
      // weights (the topic is keyless, depth 1: another writer's sample can
      // replace ours before it is read): send them again, at most once a second.
      // An answer to weights of an earlier trainer process (we are a restart)
      // means the same: it has not seen ours yet.
      const bool behind = g.policy_version < learner_.version() ||
                          g.trainer_incarnation != Incarnation();
      if (r == OfferResult::kStale && behind &&
          Clock::now() - last_republish_ > std::chrono::seconds(1)) {
        last_republish_ = Clock::now();
        if (republished_++ == 0)
          Log("agent " + std::to_string(g.agent_id) + " answered version " +
              std::to_string(g.policy_version) +
              (g.trainer_incarnation != Incarnation() ? " of an earlier trainer process"
                                                      : " < " + std::to_string(learner_.version())) +
              ": re-sending the weights (further re-sends are counted)");
        PublishWeights();
      }
      if (r == OfferResult::kWrongSize && agg_.wrong_size() == 1)
        Log("dropped a gradient of agent " + std::to_string(g.agent_id) + " with " +
            std::to_string(g.grad.size()) + " values (" +
            std::to_string(learner_.network().num_params()) + " parameters; further ones counted)");
      if (r == OfferResult::kAccepted && !round_open_) {
        round_open_ = true;
        round_first_ = Clock::now();
      }
    }
  }
}

// Only members this topology can have: a stray heartbeat must neither stall
// a round nor keep the trainer waiting at the end.
bool TrainerNode::Known(const bus::MemberMsg& m) const {
  const auto& t = cfg_.topology();
  if (m.role == MemberRole::kWorld) return m.id >= 0 && m.id < t.worlds();
  return m.world_id >= 0 && m.world_id < t.worlds() && m.drone_id >= 0 &&
         m.drone_id < t.drones_per_world() && m.id == AgentId(m.world_id, m.drone_id);
}

int TrainerNode::Required(Clock::time_point now) const {
  std::set<int32_t> members;
  members_.ForEachAlive(MemberRole::kAgent, now, [&](const bus::MemberMsg& m) {
    if (Known(m) && m.state == MemberState::kRunning) members.insert(m.id);
  });
  for (int32_t id : agg_.agents()) members.insert(id);
  const double q = cfg_.topology().round_quorum() * double(members.size());
  return std::max(1, int(std::ceil(q - 1e-9)));
}

void TrainerNode::CloseRound(bool timed_out) {
  if (round_in_update_ == 0) {
    // One rollout of T steps x B envs from each world that took part.
    env_steps_ += int64_t(cfg_.learner().rollout_steps()) * cfg_.topology().envs_per_world() *
                  std::max(1, agg_.worlds());
  }
  agents_sum_ += agg_.count();
  agg_.Average(grad_);
  const bus::RolloutStats s = agg_.MeanStats();
  grad_norm_ += learner_.Apply(grad_.data(), env_steps_);
  const auto& L = cfg_.learner();
  loss_[0] += s.policy_loss + L.value_coef() * s.value_loss - L.entropy_coef() * s.entropy;
  loss_[1] += s.policy_loss, loss_[2] += s.value_loss, loss_[3] += s.entropy;
  loss_[4] += s.approx_kl, loss_[5] += s.clip_fraction;
  round_ms_ += 1000 * Seconds(Clock::now() - round_first_);
  timeouts_ += timed_out;
  ++rounds_;
  ++round_;
  if (first_round_) {
    first_round_ = false;
    if (resumed_)
      Log("recovered: first round closed " + std::to_string(MsSinceStart()) +
          " ms after start (version " + std::to_string(learner_.version()) + ")");
  }
  PublishWeights();
  agg_.Begin(learner_.version(), round_, Incarnation());
  round_open_ = false;
  if (++round_in_update_ >= L.epochs() * L.minibatches()) {
    explained_variance_ = s.explained_variance;
    EndUpdate();
  }
}

void TrainerNode::EndUpdate() {
  ++updates_;
  round_in_update_ = 0;
  episodes_ += ep_;
  if (ep_ > 0) {  // ~100-episode exponential window, as PpoTrainer's progress line
    const double w = std::min(1.0, ep_ / 100.0);
    recent_success_ = (1 - w) * recent_success_ + w * double(ep_success_) / ep_;
  }
  if (ret_n_ > 0) {
    const double w = std::min(1.0, ret_n_ / 100.0);
    recent_return_ = (1 - w) * recent_return_ + w * ret_sum_ / ret_n_;
  }
  const double k = 1.0 / std::max(1, rounds_);
  const auto now = Clock::now();
  const double seconds = Seconds(now - update_start_);
  log_->Metrics(
      {{"env_steps", double(env_steps_)},
       {"updates", double(updates_)},
       {"episodes", double(episodes_)},
       {"charts/success_rate", recent_success_},
       {"charts/episodic_return", recent_return_},
       {"charts/episode_length", ep_ ? ep_length_ / ep_ : 0.0},
       {"charts/learning_rate", learner_.LearningRate(env_steps_)},
       {"losses/loss", loss_[0] * k},
       {"losses/policy_loss", loss_[1] * k},
       {"losses/value_loss", loss_[2] * k},
       {"losses/entropy", loss_[3] * k},
       {"losses/approx_kl", loss_[4] * k},
       {"losses/clip_fraction", loss_[5] * k},
       {"losses/explained_variance", explained_variance_},
       {"losses/grad_norm", grad_norm_ * k},
       {"perf/update_s", seconds},
       {"perf/round_ms", round_ms_ * k},
       {"perf/steps_per_s", seconds > 0 ? double(env_steps_ - steps_at_update_) / seconds : 0.0},
       {"runtime/agents_per_round", agents_sum_ * k},
       {"runtime/round_timeouts", double(timeouts_)},
       {"runtime/stale_gradients", double(agg_.stale() - stale_at_update_)}});
  stale_at_update_ = agg_.stale();
  steps_at_update_ = env_steps_;
  for (double& l : loss_) l = 0;
  grad_norm_ = round_ms_ = 0;
  rounds_ = timeouts_ = agents_sum_ = 0;
  ep_ = ep_success_ = ret_n_ = 0;
  ep_length_ = ret_sum_ = 0;
  update_start_ = now;
  log_->Progress(env_steps_, cfg_.learner().total_env_steps(), recent_success_, recent_return_);
  if (env_steps_ >= next_ckpt_) {
    SaveCheckpoint(log_->dir() + "/checkpoint.pb");
    while (next_ckpt_ <= env_steps_) next_ckpt_ += cfg_.logging().checkpoint_every_env_steps();
  }
  if (next_eval_ > 0 && env_steps_ >= next_eval_) {
    Evaluate();
    while (next_eval_ <= env_steps_) next_eval_ += cfg_.eval().every_env_steps();
  }
}

// The current weights on the eval suite, in this process (PpoTrainer::
// EvaluateNow): the agents collect the next rollout meanwhile.
void TrainerNode::Evaluate() {
  if (eval_scenarios_.empty()) return;
  auto policy =
      MakeLearnedPolicy(learner_.network(), cfg_.eval().deterministic(), cfg_.seed(), "learned");
  const EvalReport r =
      uavloc::Evaluate(*policy, eval_scenarios_, cfg_.topology().drones_per_world(), cfg_.env());
  const EvalSummary& s = r.overall;
  log_->Eval(env_steps_, s);
  std::ostringstream o;
  o << "eval @ " << env_steps_ << " steps: success " << 100 * s.success_rate << "%  avg steps "
    << s.avg_steps << "  steps/oracle " << s.steps_over_oracle;
  Log(o.str());
}

void TrainerNode::Finish(bool interrupted) {
  SaveCheckpoint(log_->dir() + "/checkpoint.pb");
  if (interrupted) {
    Log("interrupted at " + std::to_string(env_steps_) + " env steps; checkpoint written to " +
        log_->dir() + "/checkpoint.pb");
    return;
  }
  learner_.SavePolicy(log_->dir() + "/policy.pb", env_steps_);
  log_->Progress(env_steps_, cfg_.learner().total_env_steps(), recent_success_, recent_return_,
                 /*force=*/true);
  Log("trained " + std::to_string(env_steps_) + " env steps in " + std::to_string(updates_) +
      " updates; policy written to " + log_->dir() + "/policy.pb; stopping the runtime");
  WriteStop(*control_w_, 1);
  // Linger (our transient-local STOP lives with its writer) until every world
  // and agent has left, at most 10 s, repeating the order: the topic is
  // keyless with depth 1, so another writer's sample could replace it.
  const auto until = Clock::now() + std::chrono::seconds(10);
  auto last_stop = Clock::now();
  while (Clock::now() < until) {
    Drain();
    if (Clock::now() - last_stop > std::chrono::milliseconds(500)) {
      last_stop = Clock::now();
      WriteStop(*control_w_, 1);
    }
    int alive = 0;
    const auto now = Clock::now();
    members_.ForEachAlive(MemberRole::kAgent, now,
                          [&](const bus::MemberMsg& m) { alive += Known(m); });
    members_.ForEachAlive(MemberRole::kWorld, now,
                          [&](const bus::MemberMsg& m) { alive += Known(m); });
    if (alive == 0) break;
    bus_->WaitAny({member_r_.get()}, std::chrono::milliseconds(100));
  }
}

int TrainerNode::Run() {
  const int64_t total = cfg_.learner().total_env_steps();
  Log("training " + cfg_.experiment() + " -> " + log_->dir() + " (" +
      std::to_string(learner_.network().num_params()) + " parameters, " +
      std::to_string(cfg_.topology().worlds()) + " worlds x " +
      std::to_string(cfg_.topology().envs_per_world()) + " envs x " +
      std::to_string(cfg_.topology().drones_per_world()) + " drones) on " +
      bus::VendorName(bus_->vendor()) + " domain " + std::to_string(bus_->domain_id()));
  if (env_steps_ >= total) {
    Finish(false);
    heartbeat_.reset();
    LogPeakRss();
    return 0;
  }
  PublishWeights();
  heartbeat_->SetState(MemberState::kRunning);
  agg_.Begin(learner_.version(), round_, Incarnation());
  update_start_ = last_wait_log_ = Clock::now();
  const auto timeout = std::chrono::milliseconds(cfg_.topology().round_timeout_ms());
  bool done = false, interrupted = false;
  while (!done) {
    if (!Drain()) {
      interrupted = true;
      break;
    }
    TakeGradients();
    const auto now = Clock::now();
    if (now - last_joining_check_ > std::chrono::seconds(1)) {
      // An agent still without weights after a second (ours were replaced
      // before it read them, see TakeGradients) gets them again.
      last_joining_check_ = now;
      bool joining = false;
      members_.ForEachAlive(MemberRole::kAgent, now, [&](const bus::MemberMsg& m) {
        joining |= Known(m) && m.state == MemberState::kJoining && m.policy_version < 0;
      });
      if (joining) PublishWeights();
    }
    if (round_open_) {
      const bool quorum = agg_.count() >= Required(now);
      if (quorum || now - round_first_ >= timeout) {
        if (!quorum)
          Log("round " + std::to_string(round_) + ": timed out after " +
              std::to_string(cfg_.topology().round_timeout_ms()) + " ms with " +
              std::to_string(agg_.count()) + " of " + std::to_string(Required(now)) +
              " gradients; proceeding");
        CloseRound(!quorum);
        done = env_steps_ >= total && round_in_update_ == 0;
        continue;
      }
    }
    if (now - last_wait_log_ > std::chrono::seconds(30)) {
      last_wait_log_ = now;
      Log("round " + std::to_string(round_) + ": " + std::to_string(agg_.count()) + " of " +
          std::to_string(Required(now)) + " gradients so far");
    }
    if (!bus_->WaitAny({grad_r_.get(), member_r_.get(), stats_r_.get(), control_->reader()},
                       std::chrono::milliseconds(200)) &&
        bus_->woken()) {
      interrupted = true;
      break;
    }
  }
  Finish(interrupted);
  std::ostringstream o;
  o << "rounds " << round_ << ", stale gradients dropped " << agg_.stale() << ", wrong size "
    << agg_.wrong_size() << ", duplicates " << agg_.duplicates() << "; weights re-sent "
    << republished_;
  Log(o.str());
  heartbeat_.reset();
  LogPeakRss();
  return 0;
}

}  // namespace

int RunTrainerNode(const NodeOptions& options, StopSignal* stop) {
  TrainerNode node(options, stop);
  return node.Run();
}

}  // namespace uavloc::node
