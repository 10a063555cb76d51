// In-process rollout collection: the agent side of every drone of a VecWorld
// (one row per env and drone, row e * drones + d), parameter sharing — every
// drone runs the same network with its own LSTM state and its own map replica.
// Map sharing goes only through MapDeltas (DeltaExchange), as over DDS.
// Crashed drones are padding (valid = 0) until their episode ends.
#pragma once

#include <memory>
#include <random>
#include <vector>

#include "agent/delta_exchange.h"
#include "agent/drone_view.h"
#include "agent/reward_scaler.h"
#include "agent/rollout.h"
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
  SwarmCollector(const proto::Config& config, int envs, uint64_t world_seed);

  int rows() const { return rows_; }
  int obs_dim() const { return obs_dim_; }
  // Zeroes the LSTM states (a new segment of training starts from fresh episodes).
  void ResetState(const nn::NetConfig& net);
  // T steps with `net`, sampling actions with `rng`; fills `rollout` and its
  // advantages. Returns env steps taken (T * envs).
  int64_t Collect(const nn::Network& net, std::mt19937_64& rng, Rollout* rollout,
                  CollectStats* stats);
  RewardScaler& scaler() { return scaler_; }

 private:
  void StartEpisode(int env);
  float SampleAction(const float* logits, std::mt19937_64& rng, int* action) const;

  proto::Config config_;
  int envs_, drones_, rows_, obs_dim_;
  VecWorld world_;
  std::vector<DroneView> views_;
  std::vector<DeltaExchange> exchange_;
  std::vector<std::mt19937_64> exchange_rng_;
  RewardScaler scaler_;
  nn::RecurrentState state_;
  std::vector<float> obs_, final_obs_;
  std::vector<uint8_t> start_, valid_;
  std::vector<int> actions_;
  std::vector<float> reward_, raw_return_;
  nn::MatX<float> logits_;
  nn::VecX<float> values_;
  // Bootstrapping truncated rows: a small separate batch.
  nn::StepWorkspace boot_ws_;
  nn::RecurrentState boot_state_;
  nn::MatX<float> boot_obs_, boot_logits_;
  nn::VecX<float> boot_values_;
};

}  // namespace uavloc
