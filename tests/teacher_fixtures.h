// Helpers shared by the imitation-teacher tests (privileged_teacher_test.cc,
// soft_teacher_test.cc) and the config tests that expect a refusal.
#pragma once

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "agent/learned/rollout.h"
#include "agent/learned/swarm_collector.h"
#include "agent/view/drone_view.h"
#include "common/config.h"
#include "common/thread_pool.h"
#include "trainer/learner.h"

namespace uavloc {

// One rollout of `c` collected in process by a fresh learner's network, over
// topology.envs_per_world envs x drones_per_world rows, as training collects.
struct CollectedRollout {
  CollectedRollout(const proto::Config& c, uint64_t world_seed)
      : learner(c, ObsDim(c)),
        rollout(c.learner().rollout_steps(),
                c.topology().envs_per_world() * c.topology().drones_per_world(),
                c.learner().seq_len(), ObsDim(c), learner.network().config()) {
    ThreadPool pool(2);
    SwarmCollector collector(c, c.topology().envs_per_world(), world_seed, &pool);
    collector.ResetState(learner.network().config());
    std::mt19937_64 rng(c.seed());
    CollectStats stats;
    collector.Collect(learner.network(), rng, &rollout, &stats);
  }
  Learner learner;
  Rollout rollout;
};

// LoadConfig with `sets` must refuse, with a message that contains `want`.
inline void ExpectConfigRefused(const std::vector<std::string>& sets, const std::string& want) {
  try {
    LoadConfig("", sets);
    ADD_FAILURE() << "expected an error naming " << want;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
  }
}

}  // namespace uavloc
