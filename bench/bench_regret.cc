// What a student's disagreements with the `rollout` teacher cost (issue 27,
// docs/rollout-passes.md, fourteenth pass). Agreement counts every
// disagreement alike; the rollout prices every move it may make
// (Policy::MoveCosts), so a disagreement can be weighed in the expected
// steps the teacher says it loses. The config's learner.init_policy flies
// (sampled actions, as in training) and the teacher labels every state with
// soft labels at temperature T (learner.imitation_temperature, forced to
// --temperature): p(a) ~ exp(-(C(a) - min C) / T), so a move's price is
// recovered as C(a) - min C = -T log(p(a) / max p). For each labelled state
// the greedy move of the policy (its argmax, as `uavloc eval` flies) and
// `belief`'s move (the belief inputs' one-hot) are priced.
//
//   build/bench/bench_regret --config C [--envs 32] [--rollouts 2] [--temperature 5]
//       [--set learner.init_policy=P] [--set F=V]...
// Progress goes to stderr, results to stdout.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "agent/learned/drone_steps.h"
#include "agent/learned/rollout.h"
#include "agent/learned/swarm_collector.h"
#include "agent/view/drone_view.h"
#include "common/config.h"
#include "common/thread_pool.h"
#include "trainer/learner.h"

namespace uavloc {
namespace {

struct Options {
  std::string path;
  std::vector<std::string> sets;
  int envs = 32, rollouts = 2;
  float temperature = 5;  // steps: prices up to ~80 T stay above float's underflow
};

Options Parse(int argc, char** argv) {
  Options o;
  if (argc % 2 == 0) throw std::invalid_argument("every option takes one value");
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--config") o.path = v;
    else if (k == "--set") o.sets.push_back(v);
    else if (k == "--envs") o.envs = std::stoi(v);
    else if (k == "--rollouts") o.rollouts = std::stoi(v);
    else if (k == "--temperature") o.temperature = std::stof(v);
    else
      throw std::invalid_argument("unknown option " + k +
                                  " (allowed: --config, --envs, --rollouts, --temperature, --set)");
  }
  if (o.path.empty()) throw std::invalid_argument("--config is required");
  if (o.envs < 1 || o.rollouts < 1)
    throw std::invalid_argument("--envs and --rollouts must be >= 1");
  if (!(o.temperature > 0)) throw std::invalid_argument("--temperature must be > 0 (steps)");
  return o;
}

// Prices of one kind of move (the policy's greedy one, or belief's).
struct Tally {
  long priced = 0, unpriced = 0, equal = 0, over_half = 0, over_two = 0;
  double regret = 0, regret_over_two = 0;
  void Add(double r, bool equal_to_teacher) {
    if (!std::isfinite(r)) {
      ++unpriced;
      return;
    }
    ++priced;
    equal += equal_to_teacher;
    regret += r;
    over_half += r > 0.5;
    if (r > 2) ++over_two, regret_over_two += r;
  }
  void Print(const char* who) const {
    const double n = priced > 0 ? double(priced) : 1.0;
    std::printf("%-14s %8ld  %9.3f  %12.3f  %9.3f  %9.3f  %17.3f  %8ld\n", who, priced,
                double(equal) / n, regret / n, double(over_half) / n, double(over_two) / n,
                regret > 0 ? regret_over_two / regret : 0.0, unpriced);
  }
};

int Run(const Options& o) {
  std::vector<std::string> sets = o.sets;
  sets.push_back("learner.imitation_temperature=" + std::to_string(o.temperature));
  const proto::Config config = LoadConfig(o.path, sets);
  if (config.learner().imitation_teacher() != "rollout")
    throw std::invalid_argument(o.path + ": learner.imitation_teacher must be \"rollout\" (it "
                                "prices the moves)");
  const proto::LearnerConfig& l = config.learner();
  const int obs_dim = ObsDim(config), belief_at = BeliefObsOffset(InputGroupsOf(config));
  Learner learner(config, obs_dim);
  const nn::Network& net = learner.network();
  ThreadPool pool(ThreadPool::Resolve(l.threads()));
  SwarmCollector collector(config, o.envs, config.seed() * 1000003ULL + 17, &pool);
  collector.ResetState(net.config());
  const int rows = o.envs * config.topology().drones_per_world();
  Rollout rollout(l.rollout_steps(), rows, l.seq_len(), obs_dim, net.config());
  std::mt19937_64 rng(config.seed());
  std::vector<int32_t> order(size_t(rollout.sequences()));
  for (size_t i = 0; i < order.size(); ++i) order[i] = int32_t(i);
  nn::SequenceBatch batch;
  nn::PpoWorkspace ws;
  Tally greedy, belief;
  CollectStats stats;
  const double t = o.temperature;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < o.rollouts; ++k) {
    collector.Collect(net, rng, &rollout, &stats);
    rollout.Gather(order, 0, int(order.size()), &batch);
    nn::ForwardSequences(net, batch, &ws);
    for (int i = 0; i < batch.rows(); ++i) {
      const int a = batch.teacher(i);
      if (batch.mask(i) == 0 || a < 0) continue;
      const auto p = batch.teacher_target.row(i);
      const auto price = [&](int m) {
        return m >= 0 && p(m) > 0 ? -t * std::log(double(p(m)) / double(p(a)))
                                  : std::numeric_limits<double>::infinity();
      };
      Eigen::Index g = 0;
      ws.logits().row(i).maxCoeff(&g);  // the first maximum, as the greedy policy
      int b = -1;
      for (int m = 0; m < kNumActions; ++m)
        if (batch.obs(i, belief_at + m) > 0.5f) b = m;
      greedy.Add(std::max(0.0, price(int(g))), g == a);
      belief.Add(std::max(0.0, price(b)), b == a);
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "rollout %d/%d, %.0f s, ETA %.0f s\n", k + 1, o.rollouts, s,
                 s / (k + 1) * (o.rollouts - k - 1));
  }
  std::printf("config %s, policy %s, %d envs x %d drones, %d rollouts of %d steps, T %.2f\n",
              o.path.c_str(), l.init_policy().c_str(), o.envs, config.topology().drones_per_world(),
              o.rollouts, rollout.steps(), t);
  std::printf("episodes ended %d, their mean length %.2f steps\n", stats.episodes,
              stats.episodes ? stats.length_sum / stats.episodes : 0.0);
  std::printf("move           decisions  = teacher  steps lost / decision  > 0.5 step  > 2 steps  "
              "share of loss > 2  unpriced\n");
  greedy.Print("policy greedy");
  belief.Print("belief");
  return 0;
}

}  // namespace
}  // namespace uavloc

int main(int argc, char** argv) {
  try {
    return uavloc::Run(uavloc::Parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_regret: %s\n", e.what());
    return 2;
  }
}
