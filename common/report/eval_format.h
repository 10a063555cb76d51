// Printing evaluation results (common/report/eval_report.h): the paper's table as text
// and one JSON object for scripts (`uavloc eval --json`, DESIGN §5).
#pragma once

#include <string>
#include <vector>

#include <google/protobuf/message.h>

#include "common/report/eval_report.h"

namespace uavloc {

// One row per report: policy, drones, episodes, success %, Wilson 95% interval
// (in %), avg steps (successful episodes only, the paper's definition),
// steps / oracle, crashes / episode, redundancy. Columns are aligned.
std::string FormatEvalTable(const std::vector<EvalReport>& reports);
// The per-layout breakdown of one report, same columns with layout first.
std::string FormatLayoutTable(const EvalReport& report);

// `uavloc eval --phases`: where the steps of the successful episodes go —
// mean steps before the first hearing (the sweep) and after it (the approach:
// a ring of candidates, then walls in the way), and how many approaches took
// over 20 steps. One line, no trailing newline.
std::string FormatPhases(const EvalReport& report);

// {"policy", "drones", "maps", "episodes", "successes", "success_rate",
//  "avg_steps", "wilson_low", "wilson_high", "steps_over_oracle",
//  "crashes_per_episode", "redundancy", "per_layout": {layout: {same summary
//  keys}}, and with `with_episodes` "episode_results": [{"scenario", "layout",
//  "success", "steps", "oracle", "crashes", "redundancy"}]}. One line, no
//  trailing newline. Rates are fractions in [0, 1]. Printed by protobuf's
//  JSON printer (common/proto/eval_report.proto; non-finite numbers as "NaN" /
//  "Infinity" strings), per_layout in key order.
std::string EvalReportJson(const EvalReport& report, const std::string& maps = "",
                           bool with_episodes = false);
std::string EvalSummaryJson(const EvalSummary& summary);

// Any message as one line of JSON: protobuf's printer (proto field names,
// defaults included) over a deterministic serialization, so map entries come in
// key order and two processes print the same bytes for the same message
// (tests/integration/eval.sh compares them). Every JSON uavloc prints.
std::string ProtoJson(const google::protobuf::Message& m);
// `s` as a JSON string literal, quotes included (", \ and control characters
// escaped): for the few JSON texts that are not a message (uavloc serve's).
std::string JsonQuote(const std::string& s);

}  // namespace uavloc
