// The learned recurrent policy behind the Policy interface (agent/search/policy.h):
// what `uavloc eval --policy FILE` and `uavloc render --policy FILE` run.
// Implemented by the learner (agent/learned/learned_policy.cc).
#pragma once

#include <memory>
#include <string>

#include "agent/mask/drone_mask.h"
#include "agent/search/policy.h"
#include "common/nn/network.h"
#include "common/proto/checkpoint.pb.h"
#include "common/proto/config.pb.h"

namespace uavloc {

// Loads a checkpoint (proto::Checkpoint) or an exported policy (proto::PolicyPb)
// from `path` and returns a batched policy that keeps one LSTM state per row
// (e * drones + d), reset on ctx.episode_start, acting deterministically
// (argmax) unless `deterministic` is false (then it samples, seeded `seed`). `env` is the environment
// it is evaluated in (observation size follows from it and the drone count;
// env.mask_drone_cells and env.mask_peer_moves shield its moves).
// Throws std::invalid_argument naming the file when it is missing, unreadable
// or not a policy.
std::unique_ptr<Policy> LoadLearnedPolicy(const std::string& path, const proto::EnvConfig& env,
                                          bool deterministic = true, uint64_t seed = 1);

// The network of a checkpoint or policy file; `meta` (optional) gets the file's
// PolicyPb (config, version, env_steps). Throws std::invalid_argument naming the file.
nn::Network LoadPolicyNetwork(const std::string& path, proto::PolicyPb* meta = nullptr);

// A policy over a copy of `net` (the trainer evaluates its current weights).
// deterministic: argmax; otherwise samples with a generator seeded `seed`.
// mask: DroneMaskOf(env) (ShieldMove on each pick, as DroneSteps::Act does,
// so both runtimes move alike).
std::unique_ptr<Policy> MakeLearnedPolicy(const nn::Network& net, bool deterministic,
                                          uint64_t seed, const std::string& name,
                                          DroneMask mask = DroneMask::kOff);

}  // namespace uavloc
