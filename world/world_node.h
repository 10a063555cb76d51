// The world process of the DDS runtime (DESIGN §1, `uavloc world`): hosts a
// VecWorld of B = topology.envs_per_world envs x N = topology.drones_per_world
// drones and steps it in lock step with its N agent processes.
//
// Per tick: publish one ObservationMsg per drone (its current readings; for an
// env that just ended, the final reading plus the first reading of the next
// episode as a reset entry), wait for the ActionMsg of that tick from every
// live drone, step, publish an EpisodeStats summary per finished episode.
// A drone whose agent's heartbeats stopped for topology.member_timeout_ms is
// declared gone (logged): its actions count as invalid, so it crashes in every
// env and at the first step of every new episode until its agent is back. A
// live but slow agent is waited for (the wait is logged, and the tick's
// observation re-sent in case a volatile sample was lost at start-up).
// Seeding: worlds of training are seeded as PpoTrainer::StartSegment seeds
// segment 0 (world 0 exactly; world w adds its own stream), so a 1-world,
// 1-drone DDS run sees the in-process run's episodes.
//
// Evaluation (--eval-suite S): one env per scenario of S (the scenarios
// `uavloc eval --maps S` loads, env e seeded as trainer/evaluate.cc seeds it);
// each env's first episode is recorded (an env that finished is replayed
// until all have, its later episodes ignored), then the world prints the
// table (or --json) of `uavloc eval`, writes --eval-out, and publishes
// COMMAND_STOP so the agents exit.
// Stops on COMMAND_STOP, SIGINT / SIGTERM or after --max-ticks ticks; prints
// throughput, step round-trip percentiles and its peak RSS at exit.
#pragma once

#include "common/node/node_runtime.h"

namespace uavloc::node {

// Returns the process exit code (0: stopped cleanly).
int RunWorldNode(const NodeOptions& options, StopSignal* stop);

}  // namespace uavloc::node
