// What an evaluation reports (the paper's metrics, DESIGN §2): one result per
// episode, their summary (success rate, average steps of successful episodes,
// Wilson 95% interval, steps / oracle, crashes, redundancy) overall and per
// layout. Shared by the in-process evaluation (trainer/evaluate.h) and the DDS
// world's decentralized one (world/world_node.cc), so neither depends on the
// other; common/report/eval_format.h prints it.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/report/crash_kinds.h"
#include "common/grid.h"

namespace uavloc {

struct EpisodeResult {
  std::string scenario, layout;
  bool success = false;
  int steps = 0;          // swarm steps taken
  int oracle = 0;         // shortest moves from the nearest start to a localizing cell
  int crashes = 0;
  double redundancy = 0;  // revisits (moves into an already visited cell) per drone-step
  std::vector<std::vector<Cell>> paths;  // per drone, when requested
  // With paths: each drone's SensorReading::heard at the last step (env.links).
  std::vector<uint32_t> final_heard;
  int targets = 1;               // env.targets
  std::vector<int> found_steps;  // the step of each find, ascending (success: all targets)
  // In-process only (uavloc eval --phases): the first step at which some drone
  // read s > 0, -1 if none did — the sweep ends there, the approach begins.
  int first_heard = -1;
  // ... and the Chebyshev distance from the first drone that heard to the
  // target then (the rollout's sweep cost prices the approach by it).
  int heard_chebyshev = -1;
};
// Fills r->targets and r->found_steps from World-style per-target found steps (-1 = not found).
void SetFinds(std::span<const int> found_step, EpisodeResult* r);

struct EvalSummary {
  int episodes = 0, successes = 0;
  double success_rate = 0, avg_steps = 0;  // avg over successful episodes (paper)
  double wilson_low = 0, wilson_high = 0;
  double steps_over_oracle = 0;            // mean of steps / oracle over successes
  double crashes_per_episode = 0, redundancy = 0;
  // Several targets (env.targets): the most per episode, the mean found per
  // episode, and the mean step of the k-th find over episodes with >= k finds.
  int targets = 1;
  double targets_found = 0;
  std::vector<double> steps_to_find;
};

struct EvalReport {
  std::string policy;
  int drones = 1;
  EvalSummary overall;
  std::vector<std::pair<std::string, EvalSummary>> per_layout;  // sorted by layout name
  std::vector<EpisodeResult> episodes;
  // Filled by the in-process evaluation only (uavloc eval --delta-stats):
  // crashes by kind summed over episodes (World::crash_kinds), the summed
  // DeltaExchange::payload_bytes of all envs, and drone ticks (drones x steps).
  CrashKinds crash_kinds;
  int64_t delta_bytes = 0, drone_ticks = 0;
  // In-process only, for docs/links.md: over every step (the reset's too) and
  // ordered pair (sender, receiver) of active drones, how many pairs there
  // were, whose delta did not reach the receiver (env.links; 0 with links
  // off) and which could not at all (out of range or below the sensitivity);
  // and the summed age in steps of the receiver's newest information about
  // the sender (its position register: step - PositionStep, step + 1 when it
  // has none).
  int64_t link_pairs = 0, links_down = 0, links_unreachable = 0;
  double info_age_sum = 0;
  // In-process only (uavloc eval --timing): wall seconds inside Policy::Act
  // and the drone decisions made there (rows of flying drones), so
  // decide_seconds / decisions is the time per decision per drone.
  double decide_seconds = 0;
  int64_t decisions = 0;
};

// Milliseconds per decision per drone inside the policy (0 without decisions).
inline double MsPerDecision(const EvalReport& r) {
  return r.decisions > 0 ? 1e3 * r.decide_seconds / double(r.decisions) : 0.0;
}

EvalSummary Summarize(const std::vector<EpisodeResult>& episodes);
// Fills report->overall and report->per_layout (sorted by layout) from report->episodes.
void SummarizeReport(EvalReport* report);
void WilsonInterval(int successes, int n, double* low, double* high);

}  // namespace uavloc
