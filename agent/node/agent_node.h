// The agent process of the DDS runtime (DESIGN §1, `uavloc agent --world-id W
// --drone D`): one drone's DroneAgent (agent/learned/drone_agent.h) wired to the bus.
//
// Training (no --checkpoint): waits for the trainer's PolicyWeights (TRANSIENT_
// LOCAL: a late joiner gets the current policy), answers every world tick
// with its ActionMsg, exchanges MapDeltas with the peers of its world — before
// observing it waits for the tick's delta of every live peer, at most
// topology.member_timeout_ms; over a lossy network it proceeds without a
// missing one and the CRDT plus the periodic full sync
// (env.map_full_sync_every) repair the replica later — and after every T
// ticks runs the update: for each of epochs x minibatches rounds it sends the
// gradient of its own minibatch (GradientMsg: agent id, policy version, round,
// valid samples, statistics), then waits for PolicyWeights of a newer version
// (re-sending the gradient every few seconds in case it was lost). Weights are
// applied by version (older ones ignored) and only between rollouts or rounds.
// Execution (--checkpoint P, no trainer): the policy of P, deterministic
// argmax; used for deployment and for decentralized evaluation.
// Crash-recovery (DESIGN §7, docs/faults.md): a silent world is waited for; a
// restarted one (larger incarnation) resets this drone's envs, LSTM states and
// replicas; weights of a resumed trainer replace any version, and the rollout
// built on later versions is dropped.
// Exits 0 on COMMAND_STOP / SIGINT / SIGTERM; prints its peak RSS at exit.
#pragma once

#include "common/node/node_runtime.h"

namespace uavloc::node {

int RunAgentNode(const NodeOptions& options, StopSignal* stop);

}  // namespace uavloc::node
