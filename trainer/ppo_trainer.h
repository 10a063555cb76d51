// In-process recurrent PPO training (`uavloc train`): world, agents and learner
// in one process, the embedded default with no DDS. One update =
//   collect T steps x B envs (agent/learned/swarm_collector), GAE,
//   epochs x minibatches of shuffled sequences: MinibatchGradient (agent/
//   drone_steps.h, the agent-side function the DDS runtime also calls) then
//   Learner::Apply (clip, Adam, the trainer side), with the loss of
//   UpdateHyper (the imitation coefficient of the env steps before it);
// plus evaluation on a schedule, metrics, progress and checkpoints.
//
// Determinism and resume: training runs in *segments* of
// logging.checkpoint_every_env_steps. Each segment starts fresh episodes in
// worlds seeded from (seed, segment) with zero LSTM state, and a checkpoint is
// written at every segment end. Resuming from one therefore restores the exact
// state (weights, Adam, RNG, reward statistics, counters) and reproduces an
// uninterrupted run bit for bit. The price: an episode running across a
// segment boundary is cut there (bootstrapped like a time limit) — at the
// default 500k-step segments and 64 envs, about one episode in 8 per env.
// The final checkpoint of a run need not be on a boundary; resuming from it
// (to train longer) starts a new segment there.
//
// Threads: learner.threads run collection and the gradients on one pool
// (agent/learned/swarm_collector.h, MinibatchGradient); results do not depend on
// their number, only on learner.parallel_parts.
#pragma once

#include <memory>
#include <string>

#include "agent/learned/drone_steps.h"
#include "agent/learned/rollout.h"
#include "agent/learned/swarm_collector.h"
#include "common/proto/config.pb.h"
#include "common/thread_pool.h"
#include "trainer/evaluate.h"
#include "trainer/learner.h"
#include "trainer/run_log.h"

namespace uavloc {

struct UpdateStats {
  nn::LossStats loss;  // means over the update's minibatches (imitation: over its labels)
  double grad_norm = 0, explained_variance = 0;
  double imitation_coef = 0;  // of this update (learner.imitation_coef's schedule)
  double seconds_collect = 0, seconds_optimise = 0;
};

class PpoTrainer {
 public:
  // resume_dir: a run directory holding checkpoint.pb, or empty for a new run.
  PpoTrainer(const proto::Config& config, const std::string& resume_dir);

  // Trains until learner.total_env_steps. Returns the path of the final policy.
  std::string Run();
  // One rollout + optimisation (public for tests and benchmarks).
  UpdateStats Update();
  EvalSummary EvaluateNow();
  // The evaluation that ends a run: the periodic one's, when it ran at these
  // very env steps (the same weights on the same scenarios would repeat its
  // result and its eval.csv row), else EvaluateNow().
  EvalSummary FinalEvaluation();

  const nn::Network& network() const { return learner_.network(); }
  int64_t env_steps() const { return env_steps_; }
  const std::string& run_dir() const { return log_->dir(); }
  void SaveCheckpoint(const std::string& path) const;

 private:
  void StartSegment();
  void LoadCheckpoint(const std::string& path);
  void WriteLearningCurve() const;

  proto::Config config_;
  int envs_;
  int64_t segment_steps_;  // env steps per segment (a multiple of one rollout)
  ThreadPool pool_;        // before the collector that uses it
  Learner learner_;
  std::unique_ptr<SwarmCollector> collector_;
  Rollout rollout_;
  std::mt19937_64 rng_;
  std::unique_ptr<RunLog> log_;
  GradientScratch scratch_;
  std::vector<float> grad_;
  RunningMeanStd return_stats_;
  int64_t env_steps_ = 0, updates_ = 0, episodes_ = 0, next_eval_ = 0;
  int64_t last_eval_steps_ = -1;  // env steps of the last EvaluateNow (-1: none)
  EvalSummary last_eval_;
  // Recent episodes for the progress line (exponential average over ~100 episodes).
  RecentEpisodes recent_;
  std::vector<Scenario> eval_scenarios_;
};

}  // namespace uavloc
