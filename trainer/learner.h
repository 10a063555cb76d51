// The optimiser side of PPO, shared by the in-process trainer and the DDS
// trainer process: the network, its optimiser step (nn::GradientStep: clipping,
// Adam, learning-rate schedule) and the policy version counter. The gradient itself is computed elsewhere
// (nn::ComputePpoGradient, inside the agent) — this boundary is what lets the
// distributed runtime send gradients instead of samples. Checkpoints of both
// trainers are written and read here, once: the optimiser state, the progress
// counters and, for the in-process trainer, its sampling state.
#pragma once

#include <cstdint>
#include <random>

#include "agent/learned/reward_scaler.h"
#include "common/nn/gradient_step.h"
#include "common/nn/network.h"
#include "common/proto/checkpoint.pb.h"
#include "common/proto/config.pb.h"

namespace uavloc {

class Learner {
 public:
  Learner(const proto::Config& config, int obs_dim);

  nn::Network& network() { return net_; }
  const nn::Network& network() const { return net_; }
  int64_t version() const { return version_; }  // optimiser steps taken

  // Clips `grad` (num_params floats) in place to learner.max_grad_norm, takes
  // one Adam step with the scheduled learning rate. Returns the norm before clipping.
  double Apply(float* grad, int64_t env_steps);
  float LearningRate(int64_t env_steps) const { return step_.LearningRate(env_steps); }

  // The progress counters every trainer keeps (in-process and DDS).
  struct Counters {
    int64_t env_steps = 0, updates = 0, episodes = 0, next_eval = 0;
  };
  // Checkpoints. Besides the learner, only the in-process trainer has a
  // sampling state to keep: `rng`, the generator of its action draws and
  // shuffles, and `returns`, the reward scaler's statistics (in the DDS runtime
  // both live in the agents and stay null; their fields are then absent).
  // Writes network, Adam, version, counters and what is given atomically to
  // `path`; throws what WriteProtoAtomic throws.
  void WriteCheckpoint(const std::string& path, const Counters& counters,
                       const std::mt19937_64* rng = nullptr,
                       const RunningMeanStd* returns = nullptr) const;
  // Reads the checkpoint at `path`, restores network, Adam, version and what
  // is given, and returns its counters. Throws std::invalid_argument naming
  // the file (also for a missing or bad rng_state when `rng` is asked for).
  Counters Resume(const std::string& path, std::mt19937_64* rng = nullptr,
                  RunningMeanStd* returns = nullptr);
  // Weights only (config, parameters, version, env steps), written atomically:
  // what deployment and `uavloc eval --policy` load.
  void SavePolicy(const std::string& path, int64_t env_steps) const;
  void Load(const proto::Checkpoint& ckpt, const std::string& source);

 private:
  void PolicyToProto(int64_t env_steps, proto::PolicyPb* policy) const;
  proto::Config config_;
  nn::Network net_;
  nn::GradientStep step_;
  int64_t version_ = 0;
};

}  // namespace uavloc
