// Evaluation metrics (contract in common/eval_report.h).
#include "common/eval_report.h"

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
  }
  report->per_layout.clear();
  for (auto& [layout, list] : by_layout) report->per_layout.emplace_back(layout, Summarize(list));
}

EvalSummary Summarize(const std::vector<EpisodeResult>& episodes) {
  EvalSummary s;
  s.episodes = int(episodes.size());
  double steps = 0, ratio = 0, crashes = 0, redundancy = 0;
  int ratios = 0;
  for (const EpisodeResult& r : episodes) {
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
  if (s.episodes > 0) {
    s.success_rate = double(s.successes) / s.episodes;
    s.crashes_per_episode = crashes / s.episodes;
    s.redundancy = redundancy / s.episodes;
  }
  if (s.successes > 0) s.avg_steps = steps / s.successes;
  if (ratios > 0) s.steps_over_oracle = ratio / ratios;
  WilsonInterval(s.successes, s.episodes, &s.wilson_low, &s.wilson_high);
  return s;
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
