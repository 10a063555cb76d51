// The trainer process: closing a round (average, Adam, weights out) and an
// update (metrics, checkpoint, evaluation), and the end of the run (class in
// trainer_node_internal.h).
#include <sstream>

#include "agent/learned/drone_steps.h"
#include "agent/learned/learned_policy.h"
#include "trainer/trainer_node_internal.h"

namespace uavloc::node {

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
  loss_[6] += s.imitation_loss;  // per round, for losses/loss (label-weighted below for its column)
  imitation_loss_sum_ += double(s.labelled) * s.imitation_loss;
  agreement_sum_ += double(s.labelled) * s.teacher_agreement;
  labelled_ += s.labelled;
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
  last_round_agents_ = agg_.agents();
  PublishWeights();
  agg_.Begin(learner_.version(), round_, Incarnation());
  round_open_ = quorum_seen_ = false;
  if (++round_in_update_ >= L.epochs() * L.minibatches()) {
    explained_variance_ = s.explained_variance;
    EndUpdate();
  }
}

void TrainerNode::EndUpdate() {
  ++updates_;
  round_in_update_ = 0;
  episodes_ += ep_;
  recent_.AddSuccesses(ep_, ep_success_);
  recent_.AddReturns(ret_n_, ret_sum_);
  const double k = 1.0 / std::max(1, rounds_);
  const auto now = Clock::now();
  const double seconds = Seconds(now - update_start_);
  nn::LossStats mean_loss;
  // The agents' loss has the imitation term with the coefficient they used,
  // that of the env steps before this update (the same in all its rounds).
  const bool imitation = cfg_.learner().imitation_coef() > 0;
  const double imitation_coef = UpdateHyper(cfg_, steps_at_update_).imitation_coef;
  mean_loss.loss = (loss_[0] + imitation_coef * loss_[6]) * k;
  mean_loss.policy_loss = loss_[1] * k;
  mean_loss.value_loss = loss_[2] * k, mean_loss.entropy = loss_[3] * k;
  mean_loss.approx_kl = loss_[4] * k, mean_loss.clip_fraction = loss_[5] * k;
  // By labels, as in-process: the agents' imitation terms of every round.
  const double per_label = 1.0 / std::max<int64_t>(1, labelled_);
  mean_loss.imitation_loss = imitation_loss_sum_ * per_label;
  mean_loss.teacher_agreement = agreement_sum_ * per_label;
  auto row = MetricsColumns(
      {env_steps_, updates_, episodes_, ep_ ? ep_length_ / ep_ : 0.0,
       learner_.LearningRate(env_steps_), mean_loss, explained_variance_, grad_norm_ * k,
       imitation ? std::optional<double>(imitation_coef) : std::nullopt},
      recent_);
  row.insert(row.end(),
             {{"perf/update_s", seconds},
              {"perf/round_ms", round_ms_ * k},
              {"perf/steps_per_s",
               seconds > 0 ? double(env_steps_ - steps_at_update_) / seconds : 0.0},
              {"runtime/agents_per_round", agents_sum_ * k},
              {"runtime/round_timeouts", double(timeouts_)},
              {"runtime/stale_gradients", double(agg_.stale() - stale_at_update_)}});
  log_->Metrics(row);
  stale_at_update_ = agg_.stale();
  steps_at_update_ = env_steps_;
  for (double& l : loss_) l = 0;
  grad_norm_ = round_ms_ = imitation_loss_sum_ = agreement_sum_ = 0;
  labelled_ = 0;
  rounds_ = timeouts_ = agents_sum_ = 0;
  ep_ = ep_success_ = ret_n_ = 0;
  ep_length_ = ret_sum_ = 0;
  update_start_ = now;
  log_->Progress(env_steps_, cfg_.learner().total_env_steps(), recent_.success(), recent_.mean_return());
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
      MakeLearnedPolicy(learner_.network(), cfg_.eval().deterministic(), cfg_.seed(), "learned",
                        DroneMaskOf(cfg_.env()));
  const EvalReport r =
      uavloc::Evaluate(*policy, eval_scenarios_, cfg_.topology().drones_per_world(), cfg_.env());
  const EvalSummary& s = r.overall;
  log_->Eval(env_steps_, s);
  WriteTeacherAgreementCurve(log_->dir(), cfg_.learner());
  std::ostringstream o;
  o << "eval @ " << env_steps_ << " steps: success " << 100 * s.success_rate << "%  avg steps "
    << s.avg_steps << "  steps/oracle " << s.steps_over_oracle;
  Log(o.str());
}

// `uavloc ctl checkpoint | eval` (docs/operating.md): carried out between
// rounds, acknowledged in our heartbeat. PAUSE and START are the worlds'.
void TrainerNode::Operate() {
  heartbeat_->SetProgress(round_);
  heartbeat_->SetDropped(agg_.stale() + agg_.wrong_size() + agg_.duplicates());
  bus::ControlMsg c;
  while (control_->Next(&c)) {
    std::string note;
    bool ok = true;
    if (c.command == bus::ControlCommand::kCheckpoint) {
      const std::string path = log_->dir() + "/checkpoint.pb";
      try {
        SaveCheckpoint(path);
        note = path + " at " + std::to_string(env_steps_) + " env steps, version " +
               std::to_string(learner_.version());
      } catch (const std::exception& e) {
        ok = false;
        note = e.what();
      }
    } else if (c.command == bus::ControlCommand::kEval) {
      ok = EvaluateSuite(c.suite, &note);
    } else {
      continue;  // the worlds' commands
    }
    Log(std::string("operator: ") + (c.command == bus::ControlCommand::kEval ? "eval" : "checkpoint") +
        (ok ? ": " : " failed: ") + note);
    heartbeat_->Ack(c.seq, ok, note);
  }
}

// The current weights on `suite` ("" = eval.suite of the config, capped at
// eval.max_scenarios like the scheduled evaluations), one row in eval.csv.
bool TrainerNode::EvaluateSuite(const std::string& suite, std::string* note) {
  std::vector<Scenario> scenarios;
  try {
    scenarios = LoadEvalScenarios(cfg_, suite);
  } catch (const std::exception& e) {
    *note = std::string("suite: ") + e.what();
    return false;
  }
  if (scenarios.empty()) {
    *note = "suite '" + suite + "' has no scenario";
    return false;
  }
  auto policy =
      MakeLearnedPolicy(learner_.network(), cfg_.eval().deterministic(), cfg_.seed(), "learned",
                        DroneMaskOf(cfg_.env()));
  const EvalReport r =
      uavloc::Evaluate(*policy, scenarios, cfg_.topology().drones_per_world(), cfg_.env());
  log_->Eval(env_steps_, r.overall);
  std::ostringstream o;
  o << (suite.empty() ? std::string("eval.suite") : suite) << " (" << scenarios.size()
    << " scenarios) at " << env_steps_ << " env steps: success " << 100 * r.overall.success_rate
    << "%, avg steps " << r.overall.avg_steps << "; row added to " << log_->dir() << "/eval.csv";
  *note = o.str();
  return true;
}

void TrainerNode::Finish(bool interrupted) {
  SaveCheckpoint(log_->dir() + "/checkpoint.pb");
  WriteTeacherAgreementCurve(log_->dir(), cfg_.learner());
  const int64_t stop = control_->stop_seq();
  if (interrupted && stop > 1) {
    // `uavloc ctl stop`: a clean end — the policy too — acknowledged in the
    // heartbeats that announce LEAVING. The others heard the same STOP.
    learner_.SavePolicy(log_->dir() + "/policy.pb", env_steps_);
    const std::string note = "stopped at " + std::to_string(env_steps_) +
                             " env steps; checkpoint.pb and policy.pb written to " + log_->dir();
    Log("operator: " + note);
    heartbeat_->Ack(stop, true, note);
    return;
  }
  if (interrupted) {
    Log("interrupted at " + std::to_string(env_steps_) + " env steps; checkpoint written to " +
        log_->dir() + "/checkpoint.pb");
    return;
  }
  learner_.SavePolicy(log_->dir() + "/policy.pb", env_steps_);
  log_->Progress(env_steps_, cfg_.learner().total_env_steps(), recent_.success(), recent_.mean_return(),
                 /*force=*/true);
  Log("trained " + std::to_string(env_steps_) + " env steps in " + std::to_string(updates_) +
      " updates; policy written to " + log_->dir() + "/policy.pb; stopping the runtime");
  // Until every world and agent of this topology has been heard and has left,
  // at most 10 s. One never heard (on a lossy link discovery of its heartbeat
  // writer can lag) may still be running: it gets the re-sent STOP too.
  StopAndLinger(
      *bus_, *control_w_, member_r_.get(), std::chrono::seconds(10), [&] { Drain(); },
      [&] {
        const auto now = Clock::now();
        auto gone = [&](MemberRole role, int32_t id) {
          return members_.Seen(role, id) && !members_.Alive(role, id, now);
        };
        const auto& t = cfg_.topology();
        for (int w = 0; w < t.worlds(); ++w) {
          if (!gone(MemberRole::kWorld, w)) return false;
          for (int d = 0; d < t.drones_per_world(); ++d)
            if (!gone(MemberRole::kAgent, AgentId(w, d))) return false;
        }
        return true;
      });
}

}  // namespace uavloc::node
