// In-process rollout collection: the agent side of every drone of a VecWorld
// (one row per env and drone, row e * drones + d), parameter sharing — every
// drone runs the same network with its own LSTM state and its own map replica.
// Map sharing goes only through MapDeltas (DeltaExchange), as over DDS.
// Crashed drones are padding (valid = 0) until their episode ends. The
// per-drone step itself (act, reward, observe, GAE) is agent/learned/drone_steps.h,
// the same code the DDS agent runs; this class feeds it a VecWorld.
//
// With a ThreadPool the envs are stepped in parallel, each with its drones'
// agent side (reward, map exchange, next observation), and the policy step
// runs on DroneSteps' parts. What is shared across envs stays on the calling
// thread in env order — action sampling, scenario resets, episode statistics,
// reward scaling — so the rollout is bit-identical for any thread count.
#pragma once

#include <memory>
#include <random>
#include <vector>

#include "agent/learned/delta_exchange.h"
#include "agent/learned/drone_steps.h"
#include "agent/view/drone_view.h"
#include "agent/learned/reward_scaler.h"
#include "agent/learned/rollout.h"
#include "common/nn/network.h"
#include "world/vec_world.h"

namespace uavloc {

// Episode-level statistics of the finished episodes, for logs.
struct CollectStats {
  int episodes = 0, successes = 0;
  double return_sum = 0;  // mean over the episode's drones of their raw return
  double length_sum = 0;
};

class SwarmCollector {
 public:
  // pool: null = single-threaded; must outlive this.
  SwarmCollector(const proto::Config& config, int envs, uint64_t world_seed,
                 ThreadPool* pool = nullptr);

  int rows() const { return rows_; }
  int obs_dim() const { return obs_dim_; }
  // Zeroes the LSTM states (a new segment of training starts from fresh episodes).
  void ResetState(const nn::NetConfig& net);
  // T steps with `net`, sampling actions with `rng`; fills `rollout` and its
  // advantages. Returns env steps taken (T * envs).
  int64_t Collect(const nn::Network& net, std::mt19937_64& rng, Rollout* rollout,
                  CollectStats* stats);
  RewardScaler& scaler() { return steps_.scaler(); }

 private:
  void StartEpisode(int env);
  void StepEnv(int env);  // world step and, if the episode goes on, its agent side
  void EndEpisode(int env, CollectStats* stats);  // after VecWorld::ResetDone

  ThreadPool* pool_;

  proto::Config config_;
  int envs_, drones_, rows_, obs_dim_;
  VecWorld world_;
  std::vector<DroneView> views_;
  std::vector<DeltaExchange> exchange_;
  std::vector<std::mt19937_64> exchange_rng_;
  DroneSteps steps_;
};

}  // namespace uavloc
