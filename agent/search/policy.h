// The one policy interface: baselines (random, frontier, belief, oracle, bayes) and the
// learned recurrent policy all decide through it, batched over envs x drones.
#pragma once

#include <memory>
#include <span>
#include <string>

#include "common/grid.h"
#include "common/map/map_replica.h"
#include "common/proto/config.pb.h"
#include "common/sensing/sensor.h"

namespace uavloc {

// What one drone may decide from. Row e * drones + d of a batch.
struct DroneContext {
  const SensorReading* reading = nullptr;  // current reading (never null)
  const MapReplica* replica = nullptr;     // the drone's own replica (never null)
  std::span<const float> obs;              // observation, ObsDim() floats
  bool episode_start = false;              // first decision of an episode: reset memory
  const Scenario* privileged = nullptr;    // ground truth, only the oracle reads it
  // Readings peers took, merged into the replica since the last decision
  // (env.share_readings; DroneView's searcher): `belief` adds them to its own.
  std::span<const SensorReading> peer_readings;
  // Also ground truth for the oracle: where the targets not yet found are now
  // (env.targets, env.target_speed); empty = privileged->target.
  std::span<const Cell> privileged_targets;
  // A peer placed in a joint plan by another drone's searcher (DroneView,
  // env.input_searcher_joint): it gets a goal and a move, but its reading is
  // no evidence (only its cell and the replica's walls are known; its readings
  // arrived in the planning drone's peer_readings).
  bool plan_only = false;
};

class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string name() const = 0;
  // Observation width a learned policy was trained with (it decides whether
  // Evaluate computes the coverage and belief inputs, InputGroupsOfWidth); 0
  // for policies that ignore `obs`, which then get neither.
  virtual int input_dim() const { return 0; }
  // actions.size() == ctx.size() == envs * drones. Inactive drones' actions are ignored.
  virtual void Act(int envs, int drones, std::span<const DroneContext> ctx,
                   std::span<int> actions) = 0;
  // A copy with the same memory (beliefs, generator state), deciding from
  // here on exactly as this one would: what the `rollout` searcher simulates.
  // nullptr for a policy that cannot be copied.
  virtual std::unique_ptr<Policy> Clone() const { return nullptr; }
  // After Act(1, 1, {c}): the score inputs of that decision (kScoreObsDim
  // floats, agent/search/move_scores.h), from the state Act left. False (out
  // untouched) for a policy that has none; `belief` has them.
  virtual bool MoveScores(const DroneContext&, std::span<float>) { return false; }
  // After Act: what each move of drone `drone` in env `env` costs, in the
  // expected steps it adds over the cheapest (kNumActions floats, +inf for a
  // move not priced, 0 at the move Act chose): the soft labels of the
  // imitation term (learner.imitation_temperature). False (out untouched)
  // for a policy that does not price its moves; `rollout` does.
  virtual bool MoveCosts(int /*env*/, int /*drone*/, std::span<float> /*out*/) const {
    return false;
  }
};

// "random", "frontier", "belief", "oracle", "bayes" or "rollout" (env.rollout
// its options); nullptr for another name.
std::unique_ptr<Policy> MakeBaselinePolicy(const std::string& name, const proto::EnvConfig& env,
                                           uint64_t seed);

}  // namespace uavloc
