// The world process's decentralized evaluation: the scenarios of a suite,
// each env's first episode recorded, the report as `uavloc eval` prints it
// (class in world_node_internal.h).
#include <iostream>
#include <stdexcept>

#include "common/proto_io.h"
#include "common/report/eval_format.h"
#include "world/suites.h"
#include "world/world_node_internal.h"

namespace uavloc::node {

void WorldNode::LoadEvalScenarios() {
  // The scenarios `uavloc eval --maps S` runs (tools/cmd_eval.cc LoadCliMaps).
  scenarios_ = LoadSuite(opt_.eval_suite, SuiteOptionsFor(drones_, cfg_.seed()));
  if (opt_.limit > 0 && size_t(opt_.limit) < scenarios_.size())
    scenarios_.resize(size_t(opt_.limit));
  if (scenarios_.empty())
    throw std::invalid_argument("--eval-suite " + opt_.eval_suite + ": no scenario");
  if (int(scenarios_.size()) > bus::kMaxEnvs)
    throw std::invalid_argument("--eval-suite " + opt_.eval_suite + ": more than 4096 scenarios");
  for (const Scenario& s : scenarios_)
    if (int(s.starts.size()) < drones_)
      throw std::invalid_argument("--eval-suite: scenario '" + s.name + "' has only " +
                                  std::to_string(s.starts.size()) + " starts for " +
                                  std::to_string(drones_) + " drones");
}

void WorldNode::RecordEval() {
  for (int e = 0; e < envs_; ++e) {
    if (recorded_[size_t(e)]) continue;
    const Grid& g = scenarios_[size_t(e)].grid;
    for (int d = 0; d < drones_; ++d) {
      const SensorReading& r = world_->Final(e, d);
      if (!r.active) continue;  // crashed now or earlier: no move made (trainer/evaluate.cc)
      uint8_t& v = visited_[size_t(e)][size_t(g.Index(r.position))];
      revisits_[size_t(e)] += v;
      v = 1;
      ++moves_[size_t(e)];
    }
  }
  for (const EpisodeSummary& s : world_->finished()) {
    if (recorded_[size_t(s.env)]) continue;
    EpisodeResult& r = results_[size_t(s.env)];
    r.success = s.success;
    r.steps = s.steps;
    r.crashes = s.crashes;
    SetFinds(std::span<const int>(s.found_step.data(), size_t(s.targets)), &r);
    r.redundancy = moves_[size_t(s.env)] > 0
                       ? double(revisits_[size_t(s.env)]) / double(moves_[size_t(s.env)])
                       : 0.0;
    recorded_[size_t(s.env)] = 1;
    ++n_recorded_;
  }
}

void WorldNode::Report() {
  EvalReport report;
  report.policy = opt_.checkpoint.empty() ? "dds" : opt_.checkpoint;
  report.drones = drones_;
  report.episodes = results_;
  SummarizeReport(&report);
  const std::string json = EvalReportJson(report, opt_.eval_suite);
  if (opt_.json) {
    std::cout << json << std::endl;
  } else {
    std::cout << "maps: " << opt_.eval_suite << " (decentralized: world + " << drones_
              << " agent processes)\n"
              << FormatEvalTable({report}) << "\nper layout:\n"
              << FormatLayoutTable(report) << std::flush;
  }
  if (!opt_.eval_out.empty()) {
    WriteFileAtomic(opt_.eval_out, json + "\n");  // a full disk keeps the previous report
  }
}

}  // namespace uavloc::node
