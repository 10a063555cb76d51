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

// One drone in 3 small envs, a small network, the `rollout` teacher on a
// short lookahead: the tests check what the labels are, not how good.
inline proto::Config SmallTeacherConfig() {
  proto::Config c;
  c.set_seed(5);
  c.mutable_topology()->set_drones_per_world(1);
  c.mutable_topology()->set_envs_per_world(3);
  auto* l = c.mutable_learner();
  l->set_rollout_steps(16), l->set_seq_len(8), l->set_minibatches(2);
  l->set_lstm_hidden(16), l->set_head_hidden(8);
  l->set_imitation_coef(1.f), l->set_imitation_env_steps(1000);
  l->set_imitation_teacher("rollout");
  auto* e = c.mutable_env();
  e->set_max_steps(40);
  e->set_train_min_rows(14), e->set_train_max_rows(18);
  e->set_train_min_cols(14), e->set_train_max_cols(18);
  e->set_train_layout_pool(3);
  e->set_coverage_inputs(true), e->set_belief_inputs(true);
  auto* r = e->mutable_rollout();
  r->set_sweep_horizon(20), r->set_horizon(8), r->set_samples(2);
  return c;
}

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
