#include "trainer/run_log.h"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "common/config.h"
#include "common/report/render.h"
#include "world/suites.h"

namespace uavloc {
namespace fs = std::filesystem;

namespace {
std::string Duration(double seconds) {
  if (!(seconds >= 0) || seconds > 1e7) return "--:--";
  char buf[32];
  const int s = int(seconds);
  std::snprintf(buf, sizeof buf, "%d:%02d:%02d", s / 3600, s / 60 % 60, s % 60);
  return buf;
}
}  // namespace

RunLog::RunLog(const proto::Config& config, const std::string& resume_dir) : config_(config) {
  if (!resume_dir.empty()) {
    dir_ = resume_dir;
    if (!fs::is_directory(dir_)) throw std::invalid_argument(dir_ + ": run directory not found");
  } else {
    std::string name = config.logging().run_name();
    if (name.empty())
      name = SuiteName(config.env().train_suite()) + "__" + config.experiment() +
             "__" + std::to_string(config.seed()) + "__" + std::to_string(std::time(nullptr));
    dir_ = (fs::path(config.logging().run_dir()) / name).string();
    fs::create_directories(dir_);
  }
  // Atomically: a resume on a full disk must not leave an empty config behind.
  WriteFileAtomic(dir_ + "/config.textproto", ResolvedConfigText(config));
  const bool fresh = resume_dir.empty();
  metrics_ = std::make_unique<AppendFile>(dir_ + "/metrics.csv", fresh);
  eval_ = std::make_unique<AppendFile>(dir_ + "/eval.csv", fresh);
  metrics_header_ = metrics_->size() > 0;
  eval_header_ = eval_->size() > 0;
  if (config.logging().tensorboard()) events_ = std::make_unique<EventFileWriter>(dir_);
  start_ = last_print_ = std::chrono::steady_clock::now();
}

void RunLog::Append(AppendFile& out, bool* has_header,
                    const std::vector<std::pair<std::string, double>>& row) {
  std::ostringstream o;
  o.precision(10);  // env_steps past 10^6 stay whole numbers (the default 6 digits rounded them)
  if (!*has_header) {
    for (size_t i = 0; i < row.size(); ++i) o << (i ? "," : "") << row[i].first;
    o << "\n";
  }
  for (size_t i = 0; i < row.size(); ++i) o << (i ? "," : "") << row[i].second;
  o << "\n";
  out.Append(o.str());
  *has_header = true;
}

void RunLog::Metrics(const std::vector<std::pair<std::string, double>>& row) {
  Append(*metrics_, &metrics_header_, row);
  Scalars(row, "");
}

void RunLog::Scalars(const std::vector<std::pair<std::string, double>>& row,
                     const std::string& prefix) {
  if (!events_) return;
  int64_t step = 0;
  std::vector<std::pair<std::string, double>> values;
  for (const auto& [name, v] : row) {
    if (name == "env_steps") {
      step = int64_t(v);
      continue;  // the x axis
    }
    values.emplace_back(prefix + name, v);
  }
  events_->Scalars(step, values);
}
void RunLog::Eval(const std::vector<std::pair<std::string, double>>& row) {
  Append(*eval_, &eval_header_, row);
  Scalars(row, "eval/");
}

void RunLog::Eval(int64_t env_steps, const EvalSummary& s) {
  Eval({{"env_steps", double(env_steps)},
        {"success_rate", s.success_rate},
        {"avg_steps", s.avg_steps},
        {"wilson_low", s.wilson_low},
        {"wilson_high", s.wilson_high},
        {"steps_over_oracle", s.steps_over_oracle},
        {"crashes_per_episode", s.crashes_per_episode}});
}

void RunLog::Progress(int64_t env_steps, int64_t total, double success_rate, double mean_return,
                      bool force) {
  if (config_.logging().quiet()) return;
  const auto now = std::chrono::steady_clock::now();
  if (start_steps_ < 0) start_steps_ = env_steps;
  const double since_print = std::chrono::duration<double, std::milli>(now - last_print_).count();
  if (!force && since_print < config_.logging().progress_every_ms()) return;
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? double(env_steps - start_steps_) / elapsed : 0;
  const double eta = rate > 0 ? double(total - env_steps) / rate : -1;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "steps %lld/%lld (%.1f%%)  %.0f steps/s  success %.1f%%  return %.1f  "
                "elapsed %s  ETA %s",
                (long long)env_steps, (long long)total, total ? 100.0 * env_steps / total : 100.0,
                rate, 100 * success_rate, mean_return, Duration(elapsed).c_str(),
                Duration(eta).c_str());
  std::cerr << buf << std::endl;
}

std::map<std::string, std::vector<double>> ReadCsvColumns(const std::string& path) {
  std::ifstream in(path);
  std::map<std::string, std::vector<double>> cols;
  std::string line;
  std::vector<std::string> names;
  if (!std::getline(in, line)) return cols;
  std::stringstream header(line);
  for (std::string n; std::getline(header, n, ',');) names.push_back(n);
  while (std::getline(in, line)) {
    std::stringstream row(line);
    size_t i = 0;
    for (std::string v; std::getline(row, v, ',') && i < names.size(); ++i)
      cols[names[i]].push_back(std::strtod(v.c_str(), nullptr));
  }
  return cols;
}

std::vector<std::pair<std::string, double>> MetricsColumns(const UpdateRow& u,
                                                           const RecentEpisodes& recent) {
  std::vector<std::pair<std::string, double>> row = {
      {"env_steps", double(u.env_steps)},
      {"updates", double(u.updates)},
      {"episodes", double(u.episodes)},
      {"charts/success_rate", recent.success()},
      {"charts/episodic_return", recent.mean_return()},
      {"charts/episode_length", u.episode_length},
      {"charts/learning_rate", u.learning_rate},
      {"losses/loss", u.loss.loss},
      {"losses/policy_loss", u.loss.policy_loss},
      {"losses/value_loss", u.loss.value_loss},
      {"losses/entropy", u.loss.entropy},
      {"losses/approx_kl", u.loss.approx_kl},
      {"losses/clip_fraction", u.loss.clip_fraction},
      {"losses/explained_variance", u.explained_variance},
      {"losses/grad_norm", u.grad_norm}};
  if (u.imitation_coef) {
    row.insert(row.end(), {{"losses/imitation_loss", u.loss.imitation_loss},
                           {"charts/imitation_coef", *u.imitation_coef},
                           {"charts/teacher_agreement", u.loss.teacher_agreement}});
  }
  return row;
}

void WriteTeacherAgreementCurve(const std::string& run_dir, const proto::LearnerConfig& learner) {
  if (learner.imitation_coef() <= 0) return;
  const auto metrics = ReadCsvColumns(run_dir + "/metrics.csv");
  const auto agreement = metrics.find("charts/teacher_agreement");
  if (agreement == metrics.end() || !metrics.count("env_steps")) return;
  std::vector<double> percent;
  for (double v : agreement->second) percent.push_back(100 * v);
  const std::string teacher = learner.imitation_teacher().empty()
                                  ? "the belief inputs' move"
                                  : "the " + learner.imitation_teacher() + " teacher";
  WriteLineChartSvg(run_dir + "/teacher_agreement.svg",
                    "Greedy moves equal to " + teacher + " (%)", "environment steps",
                    {{"agreement %", metrics.at("env_steps"), percent}}, "%");
}

}  // namespace uavloc
