// A training run's directory and what goes into it: the resolved config,
// metrics.csv (one row per update), eval.csv (one row per evaluation), the
// same rows as TensorBoard scalars (logging.tensorboard, common/report/tb_events.h)
// and the live progress line on stderr (steps, steps/s, success rate, return, ETA).
// Run names follow cleanrl: {suite}__{experiment}__{seed}__{unixtime}.
#pragma once

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/nn/ppo_loss.h"
#include "common/proto/config.pb.h"
#include "common/proto_io.h"
#include "common/report/tb_events.h"
#include "trainer/evaluate.h"

namespace uavloc {

// The ~100-episode exponential window behind the progress line and the
// charts/success_rate and charts/episodic_return columns (both trainers).
class RecentEpisodes {
 public:
  void AddSuccesses(int episodes, int successes) {
    if (episodes <= 0) return;
    const double w = std::min(1.0, episodes / 100.0);
    success_ = (1 - w) * success_ + w * double(successes) / episodes;
  }
  void AddReturns(int episodes, double return_sum) {
    if (episodes <= 0) return;
    const double w = std::min(1.0, episodes / 100.0);
    return_ = (1 - w) * return_ + w * return_sum / episodes;
  }
  double success() const { return success_; }
  double mean_return() const { return return_; }

 private:
  double success_ = 0, return_ = 0;
};

// What every metrics.csv row starts with, in-process or DDS; each trainer
// appends its own perf/ and runtime/ columns.
struct UpdateRow {
  int64_t env_steps = 0, updates = 0, episodes = 0;
  double episode_length = 0, learning_rate = 0;
  nn::LossStats loss;  // means over the update's minibatches (the imitation terms: per label)
  double explained_variance = 0, grad_norm = 0;
  // The update's imitation coefficient; none: the run has no imitation term
  // (learner.imitation_coef 0), and the row no imitation columns — a fixed
  // header per run.
  std::optional<double> imitation_coef;
};
std::vector<std::pair<std::string, double>> MetricsColumns(const UpdateRow& u,
                                                           const RecentEpisodes& recent);

// With the imitation term: <run_dir>/teacher_agreement.svg, the share of the
// policy's greedy moves that are its teacher's, one point per metrics.csv row.
void WriteTeacherAgreementCurve(const std::string& run_dir, const proto::LearnerConfig& learner);

class RunLog {
 public:
  // Creates (or, when resuming, reopens for append) the run directory.
  RunLog(const proto::Config& config, const std::string& resume_dir);
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

  const std::string& dir() const { return dir_; }
  // Appends one row; the header is fixed by the first call's keys (in order).
  void Metrics(const std::vector<std::pair<std::string, double>>& row);
  void Eval(const std::vector<std::pair<std::string, double>>& row);
  // The eval.csv row of one evaluation (one format for in-process and DDS trainers).
  void Eval(int64_t env_steps, const EvalSummary& s);
  // Prints the progress line at most every logging.progress_every_ms.
  void Progress(int64_t env_steps, int64_t total, double success_rate, double mean_return,
                bool force = false);

 private:
  // One row (and the header first, if not yet written) as one record.
  void Append(AppendFile& out, bool* has_header,
              const std::vector<std::pair<std::string, double>>& row);
  proto::Config config_;
  std::string dir_;
  // Scalars at x = the row's env_steps; eval.csv's columns as eval/<name>.
  void Scalars(const std::vector<std::pair<std::string, double>>& row, const std::string& prefix);
  std::unique_ptr<AppendFile> metrics_, eval_;
  std::unique_ptr<EventFileWriter> events_;  // null unless logging.tensorboard
  bool metrics_header_ = false, eval_header_ = false;
  std::chrono::steady_clock::time_point start_, last_print_;
  int64_t start_steps_ = -1;
};

// Reads a CSV written by RunLog (header + numeric rows) into columns.
std::map<std::string, std::vector<double>> ReadCsvColumns(const std::string& path);

}  // namespace uavloc
