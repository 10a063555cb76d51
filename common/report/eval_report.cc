// Evaluation metrics (contract in common/report/eval_report.h).
#include "common/report/eval_report.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace uavloc {

void SummarizeReport(EvalReport* report) {
  report->overall = Summarize(report->episodes);
  std::map<std::string, std::vector<EpisodeResult>> by_layout;  // scalars only, no paths
  for (const EpisodeResult& r : report->episodes) {
    EpisodeResult& c = by_layout[r.layout].emplace_back();
    c.success = r.success;
    c.steps = r.steps;
    c.oracle = r.oracle;
    c.crashes = r.crashes;
    c.redundancy = r.redundancy;
    c.targets = r.targets;
    c.found_steps = r.found_steps;
  }
  report->per_layout.clear();
  for (auto& [layout, list] : by_layout) report->per_layout.emplace_back(layout, Summarize(list));
}

EvalSummary Summarize(const std::vector<EpisodeResult>& episodes) {
  EvalSummary s;
  s.episodes = int(episodes.size());
  double steps = 0, ratio = 0, crashes = 0, redundancy = 0;
  int ratios = 0;
  std::vector<int> finds;  // episodes with >= k + 1 finds
  for (const EpisodeResult& r : episodes) {
    s.targets = std::max(s.targets, r.targets);
    s.targets_found += double(r.found_steps.size());
    if (s.steps_to_find.size() < r.found_steps.size()) {
      s.steps_to_find.resize(r.found_steps.size(), 0.0);
      finds.resize(r.found_steps.size(), 0);
    }
    for (size_t k = 0; k < r.found_steps.size(); ++k) {
      s.steps_to_find[k] += r.found_steps[k];
      ++finds[k];
    }
    crashes += r.crashes;
    redundancy += r.redundancy;
    if (!r.success) continue;
    ++s.successes;
    steps += r.steps;
    if (r.oracle > 0) {
      ratio += double(r.steps) / r.oracle;
      ++ratios;
    }
  }
  for (size_t k = 0; k < finds.size(); ++k) s.steps_to_find[k] /= finds[k];
  if (s.episodes > 0) {
    s.targets_found /= s.episodes;
    s.success_rate = double(s.successes) / s.episodes;
    s.crashes_per_episode = crashes / s.episodes;
    s.redundancy = redundancy / s.episodes;
  }
  if (s.successes > 0) s.avg_steps = steps / s.successes;
  if (ratios > 0) s.steps_over_oracle = ratio / ratios;
  WilsonInterval(s.successes, s.episodes, &s.wilson_low, &s.wilson_high);
  return s;
}

void SetFinds(std::span<const int> found_step, EpisodeResult* r) {
  r->targets = int(found_step.size());
  r->found_steps.clear();
  for (int step : found_step)
    if (step >= 0) r->found_steps.push_back(step);
  std::sort(r->found_steps.begin(), r->found_steps.end());
}

void WilsonInterval(int successes, int n, double* low, double* high) {
  // E. B. Wilson (1927), score interval at 95% (z = 1.96); [0, 1] without data.
  if (n <= 0) {
    *low = 0;
    *high = 1;
    return;
  }
  constexpr double z = 1.96;
  const double p = double(successes) / n, z2 = z * z;
  const double denom = 1 + z2 / n;
  const double center = (p + z2 / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / denom;
  *low = std::max(0.0, center - half);
  *high = std::min(1.0, center + half);
}

}  // namespace uavloc
