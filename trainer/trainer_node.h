// The trainer process of the DDS runtime (DESIGN §1, `uavloc trainer`): the
// Learner (clip + Adam + version) behind DD-PPO style synchronous rounds
// (Wijmans et al. 2020).
//
// Publishes PolicyWeights (TRANSIENT_LOCAL depth 1, so late joiners get the
// current policy) at start and after every round. A round collects the
// gradients tagged with the current version and round from the agents
// (trainer/round_aggregator.h drops stale, wrongly sized and duplicate ones)
// until ceil(topology.round_quorum x members) have arrived — members are the
// agents whose Member heartbeat is fresh and says RUNNING (collecting), plus
// any agent that sent a gradient this round — or topology.round_timeout_ms
// after the round's first gradient; then averages them weighted by sample
// count in agent-id order (deterministic), applies them and publishes
// version + 1. epochs x minibatches rounds make one update; each update adds
// T x B env steps per world that contributed, writes a metrics.csv row
// (trainer/run_log.h) and, on PpoTrainer's schedule, a checkpoint
// (Learner::Save + WriteProtoAtomic) and an evaluation of the current
// weights. After learner.total_env_steps it writes checkpoint.pb and
// policy.pb, publishes COMMAND_STOP (every process exits) and exits 0.
// --resume RUN_DIR continues from RUN_DIR/checkpoint.pb (weights, Adam,
// counters; the agents' reward statistics restart).
#pragma once

#include "common/node/node_runtime.h"

namespace uavloc::node {

int RunTrainerNode(const NodeOptions& options, StopSignal* stop);

}  // namespace uavloc::node
