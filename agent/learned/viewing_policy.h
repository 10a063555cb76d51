// The learned policy for callers that give it no observation: it keeps a
// DroneView of its own, fed each context's reading, and builds the inputs the
// network was trained with from it. What the `rollout` searcher flies as its
// base with env.rollout.base_policy (policy rollout, expert iteration's next
// step): its simulations pass a reading and a replica only. Clone() copies the
// recurrent state and the view, whose copy keeps its searcher's memory, so a
// clone decides from there on exactly as the original would.
//
// On the real steps the view takes the context's replica (so a floor plan and
// merged deltas count as they do for the drone); a clone, flown in a
// simulation, keeps its own, learning only what it senses there. One env and
// one drone per policy: a peer's recurrent state is private to it.
#pragma once

#include <memory>
#include <string>

#include "agent/search/policy.h"
#include "common/nn/network.h"
#include "common/proto/config.pb.h"

namespace uavloc {

// Deterministic (argmax), shielded as env.mask_drone_cells / mask_peer_moves
// say (as LearnedPolicy). `env` fixes the view: the input searcher and the
// signal the network was trained with. Throws std::invalid_argument when the
// network's input width is not an observation's.
std::unique_ptr<Policy> MakeViewingPolicy(std::shared_ptr<const nn::Network> net,
                                          const proto::EnvConfig& env, const std::string& name);

// Registers the loader of env.rollout.base_policy with the `rollout` searcher
// (SetRolloutBaseLoader, agent/search/baselines.h). Call once from main().
void EnableLearnedRolloutBase();

}  // namespace uavloc
