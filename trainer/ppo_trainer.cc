#include "trainer/ppo_trainer.h"

#include <chrono>
#include <filesystem>
#include <iostream>

#include "agent/learned/learned_policy.h"
#include "common/config.h"
#include "common/nn/ppo_loss.h"
#include "common/proto_io.h"
#include "common/report/render.h"
#include "world/suites.h"

namespace uavloc {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

int Envs(const proto::Config& c) { return c.topology().worlds() * c.topology().envs_per_world(); }

}  // namespace

PpoTrainer::PpoTrainer(const proto::Config& config, const std::string& resume_dir)
    : config_(config),
      envs_(Envs(config)),
      pool_(ThreadPool::Resolve(config.learner().threads())),
      learner_(config, ObsDim(config)),
      rollout_(config.learner().rollout_steps(), envs_ * config.topology().drones_per_world(),
               config.learner().seq_len(), ObsDim(config), learner_.network().config()),
      rng_(config.seed()) {
  const int64_t per_rollout = int64_t(config.learner().rollout_steps()) * envs_;
  const int64_t every = config.logging().checkpoint_every_env_steps();
  segment_steps_ = every > 0
                       ? std::max<int64_t>(1, (every + per_rollout - 1) / per_rollout) * per_rollout
                       : INT64_MAX;
  grad_.assign(size_t(learner_.network().num_params()), 0.f);
  eval_scenarios_ = LoadEvalScenarios(config);
  next_eval_ = config.eval().every_env_steps();
  log_ = std::make_unique<RunLog>(config, resume_dir);
  if (!resume_dir.empty()) LoadCheckpoint(resume_dir + "/checkpoint.pb");
}

void PpoTrainer::StartSegment() {
  const uint64_t segment = segment_steps_ == INT64_MAX ? 0 : uint64_t(env_steps_ / segment_steps_);
  // Worlds of segment k are seeded from (seed, k): a resumed run rebuilds them identically.
  const uint64_t world_seed = config_.seed() * 1000003ULL + segment * 7777777ULL + 17;
  collector_ = std::make_unique<SwarmCollector>(config_, envs_, world_seed, &pool_);
  collector_->ResetState(learner_.network().config());
  collector_->scaler().stats() = return_stats_;
}

UpdateStats PpoTrainer::Update() {
  UpdateStats out;
  if (!collector_ || (segment_steps_ != INT64_MAX && env_steps_ % segment_steps_ == 0)) StartSegment();
  // The loss of this update: its imitation coefficient from the env steps
  // before its rollout (the DDS agent derives the same from its weights'
  // version, agent/learned/drone_steps.h).
  const nn::PpoHyper hyper = UpdateHyper(config_, env_steps_);
  auto t0 = Clock::now();
  CollectStats cs;
  env_steps_ += collector_->Collect(learner_.network(), rng_, &rollout_, &cs);
  return_stats_ = collector_->scaler().stats();
  episodes_ += cs.episodes;
  recent_.AddSuccesses(cs.episodes, cs.successes);
  recent_.AddReturns(cs.episodes, cs.return_sum);
  out.seconds_collect = Seconds(t0);

  t0 = Clock::now();
  const auto& L = config_.learner();
  // The rounds of the DDS runtime, one agent's gradient each: the same
  // MinibatchGradient, then the trainer's Apply.
  int n_stats = 0;
  for (int k = 0; k < L.epochs() * L.minibatches(); ++k) {
    const nn::LossStats s = MinibatchGradient(learner_.network(), rollout_, L, hyper, k, rng_,
                                              &scratch_, grad_.data(), &pool_);
    out.grad_norm += learner_.Apply(grad_.data(), env_steps_);
    out.loss.loss += s.loss, out.loss.policy_loss += s.policy_loss;
    out.loss.value_loss += s.value_loss, out.loss.entropy += s.entropy;
    out.loss.approx_kl += s.approx_kl, out.loss.clip_fraction += s.clip_fraction;
    out.loss.n_valid += s.n_valid;
    // Weighted by labels: a minibatch without any must not pull the mean to 0.
    out.loss.imitation_loss += s.imitation_loss * s.n_labelled;
    out.loss.teacher_agreement += s.teacher_agreement * s.n_labelled;
    out.loss.n_labelled += s.n_labelled;
    ++n_stats;
  }
  const double k = 1.0 / std::max(1, n_stats);
  out.loss.loss *= k, out.loss.policy_loss *= k, out.loss.value_loss *= k, out.loss.entropy *= k;
  out.loss.approx_kl *= k, out.loss.clip_fraction *= k, out.grad_norm *= k;
  const double per_label = 1.0 / std::max(1, out.loss.n_labelled);
  out.loss.imitation_loss *= per_label, out.loss.teacher_agreement *= per_label;
  out.imitation_coef = hyper.imitation_coef;
  out.explained_variance = rollout_.ExplainedVariance();
  out.seconds_optimise = Seconds(t0);
  ++updates_;

  auto row = MetricsColumns({env_steps_, updates_, episodes_,
                             cs.episodes ? cs.length_sum / cs.episodes : 0.0,
                             learner_.LearningRate(env_steps_), out.loss, out.explained_variance,
                             out.grad_norm,
                             L.imitation_coef() > 0 ? std::optional<double>(out.imitation_coef)
                                                    : std::nullopt},
                            recent_);
  row.insert(row.end(),
             {{"perf/collect_s", out.seconds_collect},
              {"perf/optimise_s", out.seconds_optimise},
              {"perf/steps_per_s",
               double(rollout_.steps()) * envs_ / (out.seconds_collect + out.seconds_optimise)}});
  log_->Metrics(row);
  return out;
}

EvalSummary PpoTrainer::EvaluateNow() {
  if (eval_scenarios_.empty()) return {};
  auto policy = MakeLearnedPolicy(learner_.network(), config_.eval().deterministic(),
                                  config_.seed(), "learned", DroneMaskOf(config_.env()));
  const EvalReport r = Evaluate(*policy, eval_scenarios_, config_.topology().drones_per_world(),
                                config_.env());
  const EvalSummary& s = r.overall;
  log_->Eval(env_steps_, s);
  last_eval_steps_ = env_steps_;
  last_eval_ = s;
  WriteLearningCurve();
  if (!config_.logging().quiet())
    std::cerr << "eval @ " << env_steps_ << " steps: success " << 100 * s.success_rate
              << "%  avg steps " << s.avg_steps << "  steps/oracle " << s.steps_over_oracle
              << std::endl;
  return s;
}

EvalSummary PpoTrainer::FinalEvaluation() {
  if (last_eval_steps_ == env_steps_) return last_eval_;
  return EvaluateNow();
}

// The curves of the run directory: the evaluations (on eval.suite) and, with
// the imitation term, the share of the policy's greedy moves that are its
// teacher's (metrics.csv, one point per update).
void PpoTrainer::WriteLearningCurve() const {
  const auto cols = ReadCsvColumns(log_->dir() + "/eval.csv");
  if (!cols.count("env_steps") || cols.at("env_steps").empty()) return;
  const std::string suite = SuiteName(config_.eval().suite());
  const auto& x = cols.at("env_steps");
  std::vector<double> success;
  for (double v : cols.at("success_rate")) success.push_back(100 * v);
  WriteLineChartSvg(log_->dir() + "/success_rate.svg", "Success rate on " + suite + " (%)",
                    "environment steps", {{"success %", x, success}}, "%");
  WriteLineChartSvg(log_->dir() + "/avg_steps.svg",
                    "Average steps of successful episodes on " + suite, "environment steps",
                    {{"avg steps", x, cols.at("avg_steps")}}, "steps");
  WriteTeacherAgreementCurve(log_->dir(), config_.learner());
}

void PpoTrainer::SaveCheckpoint(const std::string& path) const {
  learner_.WriteCheckpoint(path, {env_steps_, updates_, episodes_, next_eval_}, &rng_,
                           &return_stats_);
}

void PpoTrainer::LoadCheckpoint(const std::string& path) {
  const Learner::Counters c = learner_.Resume(path, &rng_, &return_stats_);
  env_steps_ = c.env_steps, updates_ = c.updates, episodes_ = c.episodes, next_eval_ = c.next_eval;
  // Periodic checkpoints sit on segment boundaries and resume bit-identically.
  // The final one of a run (at total_env_steps) may not: resuming it starts a
  // fresh segment there — deterministic, but not what an uninterrupted longer
  // run would have done.
  collector_.reset();
}

std::string PpoTrainer::Run() {
  const int64_t total = config_.learner().total_env_steps();
  const std::string ckpt = log_->dir() + "/checkpoint.pb";
  if (!config_.logging().quiet())
    std::cerr << "training " << config_.experiment() << " -> " << log_->dir() << " ("
              << learner_.network().num_params() << " parameters, " << envs_ << " envs x "
              << config_.topology().drones_per_world() << " drones, " << pool_.threads()
              << " threads)" << std::endl;
  while (env_steps_ < total) {
    Update();
    log_->Progress(env_steps_, total, recent_.success(), recent_.mean_return());
    if (segment_steps_ != INT64_MAX && env_steps_ % segment_steps_ == 0) SaveCheckpoint(ckpt);
    if (next_eval_ > 0 && env_steps_ >= next_eval_) {
      EvaluateNow();
      while (next_eval_ <= env_steps_) next_eval_ += config_.eval().every_env_steps();
    }
  }
  log_->Progress(env_steps_, total, recent_.success(), recent_.mean_return(), /*force=*/true);
  SaveCheckpoint(ckpt);
  const std::string policy = log_->dir() + "/policy.pb";
  learner_.SavePolicy(policy, env_steps_);
  if (!config_.logging().quiet()) std::cerr << "policy written to " << policy << std::endl;
  return policy;
}

}  // namespace uavloc
