// Runs a policy over a list of scenarios with N drones and reports the paper's
// metrics (success rate, average steps of successful episodes) plus Wilson 95%
// interval, steps / oracle, crashes and redundancy, overall and per layout.
#pragma once

#include <string>
#include <vector>

#include "agent/policy.h"
#include "common/grid.h"
#include "common/proto/config.pb.h"

namespace uavloc {

struct EpisodeResult {
  std::string scenario, layout;
  bool success = false;
  int steps = 0;          // swarm steps taken
  int oracle = 0;         // shortest moves from the nearest start to a localizing cell
  int crashes = 0;
  double redundancy = 0;  // revisits (moves into an already visited cell) per drone-step
  std::vector<std::vector<Cell>> paths;  // per drone, when requested
};

struct EvalSummary {
  int episodes = 0, successes = 0;
  double success_rate = 0, avg_steps = 0;  // avg over successful episodes (paper)
  double wilson_low = 0, wilson_high = 0;
  double steps_over_oracle = 0;            // mean of steps / oracle over successes
  double crashes_per_episode = 0, redundancy = 0;
};

struct EvalReport {
  std::string policy;
  int drones = 1;
  EvalSummary overall;
  std::vector<std::pair<std::string, EvalSummary>> per_layout;  // sorted by layout name
  std::vector<EpisodeResult> episodes;
};

// All scenarios run as one batch (one env each), without auto-reset.
EvalReport Evaluate(Policy& policy, const std::vector<Scenario>& scenarios, int drones,
                    const proto::EnvConfig& env, bool record_paths = false);

EvalSummary Summarize(const std::vector<EpisodeResult>& episodes);
void WilsonInterval(int successes, int n, double* low, double* high);

}  // namespace uavloc
