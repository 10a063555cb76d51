// Runs a policy over a list of scenarios with N drones and reports the paper's
// metrics (success rate, average steps of successful episodes) plus Wilson 95%
// interval, steps / oracle, crashes and redundancy, overall and per layout.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "agent/search/policy.h"
#include "common/report/eval_report.h"
#include "common/grid.h"
#include "common/proto/config.pb.h"

namespace uavloc {

// Called after every batch step with the episodes finished so far and the
// total (for progress lines).
using EvalProgress = std::function<void(int finished, int total)>;

// All scenarios run as one batch (one env each), without auto-reset.
// env.floor_plan: each drone's replica starts with the scenario's walls.
EvalReport Evaluate(Policy& policy, const std::vector<Scenario>& scenarios, int drones,
                    const proto::EnvConfig& env, bool record_paths = false,
                    const EvalProgress& progress = {});

// The scenarios a training run evaluates on: `suite` (a name or path; empty =
// the config's eval.suite) as `uavloc eval --drones N` loads it for the
// config's drones_per_world and seed, capped at eval.max_scenarios.
std::vector<Scenario> LoadEvalScenarios(const proto::Config& config,
                                        const std::string& suite = "");


}  // namespace uavloc
