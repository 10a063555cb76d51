// How far a student of the `rollout` teacher can agree with it: two
// collectors that differ only in env.rollout.seed fly the same episodes (the
// same policy and action draws; a label is never an input, so the
// observations stay equal) and each labels every state with its teacher's
// move. Where the two labels differ, the label is the teacher's sampling
// noise, which no student can predict: the share of equal labels bounds the
// agreement a student can reach (issue 27, docs/rollout-passes.md, ninth
// pass). Also printed: how often the label is not `belief`'s move (the belief
// inputs' one-hot), and the equal share among those states.
//   build/bench/bench_teacher_noise --config C [--envs 16] [--rollouts 1] [--set F=V]...
// The config's learner.init_policy flies (widened to the config's inputs);
// the teacher is learner.imitation_teacher. Progress goes to stderr.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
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
namespace {

struct Counts {
  long labelled = 0, equal = 0, off_belief = 0, off_belief_equal = 0;
};

// Row r's belief move at step t (the one-hot's index), -1 if none is set.
int BeliefMove(Rollout& rollout, int t, int r, int obs_dim, int belief_at) {
  const float* obs = rollout.obs(t) + size_t(r) * size_t(obs_dim);
  for (int k = 0; k < kNumActions; ++k)
    if (obs[belief_at + k] > 0.5f) return k;
  return -1;
}

void Tally(Rollout& a, const Rollout& b, int obs_dim, int belief_at, Counts* c) {
  for (int t = 0; t < a.steps(); ++t)
    for (int r = 0; r < a.rows(); ++r) {
      const int la = a.teacher(t, r), lb = b.teacher(t, r);
      if (la < 0 || lb < 0) continue;
      ++c->labelled;
      c->equal += la == lb;
      const int belief = BeliefMove(a, t, r, obs_dim, belief_at);
      if (la != belief || lb != belief) {
        ++c->off_belief;
        c->off_belief_equal += la == lb;
      }
    }
}

int Run(int argc, char** argv) {
  std::string path;
  std::vector<std::string> sets;
  int envs = 16, rollouts = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--config")) path = argv[i + 1];
    else if (!std::strcmp(argv[i], "--envs")) envs = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--rollouts")) rollouts = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--set")) sets.push_back(argv[i + 1]);
    else throw std::invalid_argument(std::string("unknown option ") + argv[i] +
                                     " (allowed: --config, --envs, --rollouts, --set)");
  }
  if (path.empty()) throw std::invalid_argument("--config is required");
  if (envs < 1 || rollouts < 1) throw std::invalid_argument("--envs and --rollouts must be >= 1");
  const proto::Config a = LoadConfig(path, sets);
  if (a.learner().imitation_teacher().empty())
    throw std::invalid_argument(path + ": learner.imitation_teacher is empty: nothing labels");
  proto::Config b = a;
  b.mutable_env()->mutable_rollout()->set_seed(a.env().rollout().seed() + 1);
  const int obs_dim = ObsDim(a);
  const int belief_at = BeliefObsOffset(InputGroupsOf(a));
  Learner learner(a, obs_dim);
  const nn::Network& net = learner.network();
  ThreadPool pool(ThreadPool::Resolve(a.learner().threads()));
  const uint64_t world_seed = a.seed() * 1000003ULL + 17;
  SwarmCollector ca(a, envs, world_seed, &pool), cb(b, envs, world_seed, &pool);
  ca.ResetState(net.config());
  cb.ResetState(net.config());
  const int rows = envs * a.topology().drones_per_world();
  Rollout ra(a.learner().rollout_steps(), rows, a.learner().seq_len(), obs_dim, net.config());
  Rollout rb = ra;
  std::mt19937_64 ga(a.seed()), gb(a.seed());
  Counts c;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < rollouts; ++k) {
    CollectStats sa, sb;
    ca.Collect(net, ga, &ra, &sa);
    cb.Collect(net, gb, &rb, &sb);
    for (int t = 0; t < ra.steps(); ++t)
      if (!std::equal(ra.action(t), ra.action(t) + rows, rb.action(t)))
        throw std::runtime_error("the two collectors flew apart at step " + std::to_string(t) +
                                 ": the labels would not be of the same states");
    Tally(ra, rb, obs_dim, belief_at, &c);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "rollout %d/%d: %ld labelled states, %.0f s, ETA %.0f s\n", k + 1,
                 rollouts, c.labelled, s, s / (k + 1) * (rollouts - k - 1));
  }
  const auto share = [](long n, long d) { return d > 0 ? double(n) / double(d) : 0.0; };
  std::printf("config %s, teacher %s, %d envs x %d drones, %d rollouts of %d steps\n",
              path.c_str(), a.learner().imitation_teacher().c_str(), envs,
              a.topology().drones_per_world(), rollouts, ra.steps());
  std::printf("labelled states %ld; the two seeds' labels equal in %.3f\n", c.labelled,
              share(c.equal, c.labelled));
  std::printf("either label not belief's move in %.3f of them; equal there in %.3f\n",
              share(c.off_belief, c.labelled), share(c.off_belief_equal, c.off_belief));
  return 0;
}

}  // namespace
}  // namespace uavloc

int main(int argc, char** argv) {
  try {
    return uavloc::Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_teacher_noise: %s\n", e.what());
    return 2;
  }
}
