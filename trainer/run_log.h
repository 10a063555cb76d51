// A training run's directory and what goes into it: the resolved config,
// metrics.csv (one row per update), eval.csv (one row per evaluation), the
// same rows as TensorBoard scalars (logging.tensorboard, common/tb_events.h)
// and the live progress line on stderr (steps, steps/s, success rate, return, ETA).
// Run names follow cleanrl: {suite}__{experiment}__{seed}__{unixtime}.
#pragma once

#include <chrono>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/proto/config.pb.h"
#include "common/tb_events.h"
#include "trainer/evaluate.h"

namespace uavloc {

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
  void Append(std::ofstream& out, bool* has_header,
              const std::vector<std::pair<std::string, double>>& row);
  proto::Config config_;
  std::string dir_;
  // Scalars at x = the row's env_steps; eval.csv's columns as eval/<name>.
  void Scalars(const std::vector<std::pair<std::string, double>>& row, const std::string& prefix);
  std::ofstream metrics_, eval_;
  std::unique_ptr<EventFileWriter> events_;  // null unless logging.tensorboard
  bool metrics_header_ = false, eval_header_ = false;
  std::chrono::steady_clock::time_point start_, last_print_;
  int64_t start_steps_ = -1;
};

// Reads a CSV written by RunLog (header + numeric rows) into columns.
std::map<std::string, std::vector<double>> ReadCsvColumns(const std::string& path);

}  // namespace uavloc
