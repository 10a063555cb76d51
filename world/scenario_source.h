// Where a vectorised world gets the scenario of each new episode.
#pragma once

#include <memory>
#include <random>

#include "common/grid.h"
#include "common/proto/config.pb.h"

namespace uavloc {

class ScenarioSource {
 public:
  virtual ~ScenarioSource() = default;
  // The scenario of the next episode of env `env_id`, with at least `drones`
  // starts. The returned reference stays valid until the second-next call for
  // the same env: a scenario drawn ahead of its reset does not overwrite the
  // one the env's running episode uses (VecWorld::PrefetchResets).
  virtual const Scenario& Next(int env_id, int drones, std::mt19937_64& rng) = 0;
};

// The training source named by env.train_suite: generated floor plans (TRAIN)
// or the authors' maps switched every env.paper_switch_every resets (PAPER_TRAIN).
std::unique_ptr<ScenarioSource> MakeTrainSource(const proto::EnvConfig& env, uint64_t seed);

}  // namespace uavloc
