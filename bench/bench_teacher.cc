// Two diagnostics of the `rollout` imitation teacher (issue 27,
// docs/rollout-passes.md, ninth pass). Both fly the config's
// learner.init_policy (widened to the config's inputs) and let
// learner.imitation_teacher label every state, as in training.
//
// --mode noise: can a student agree with its teacher at all? Two collectors
// that differ only in env.rollout.seed fly the same episodes (the same policy
// and action draws; a label is never an input, so the observations stay
// equal) and each labels every state. Where the labels differ, the label is
// the teacher's sampling noise, which no student can predict: the share of
// equal labels bounds a student's agreement. Also printed: how often a label
// is not `belief`'s move (the belief inputs' one-hot), and the equal share
// among those states.
//
// --mode fit: can the network learn the teacher's move when labels are
// plentiful? In training each rollout's labels serve a few passes and are
// dropped. Here --rollouts rollouts are collected once, then the network is
// fitted to the labels alone (the imitation loss: no PPO, value or entropy
// term) for --epochs passes over all but the last --held-out rollouts,
// printing the agreement on the fitted and on the held-out rollouts after
// each pass. With --out, writes the fitted policy for `uavloc eval --policy`.
//
//   build/bench/bench_teacher --mode noise --config C [--envs 16] [--rollouts 1] [--set F=V]...
//   build/bench/bench_teacher --mode fit --config C [--envs 32] [--rollouts 12]
//       [--held-out 2] [--epochs 30] [--out P] [--set F=V]...
// Progress goes to stderr, results to stdout.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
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
  std::string mode, path, out;
  std::vector<std::string> sets;
  int envs = 0, rollouts = 0, held_out = 2, epochs = 30;  // 0: the mode's default
};

Options Parse(int argc, char** argv) {
  Options o;
  if (argc % 2 == 0) throw std::invalid_argument("every option takes one value");
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--mode") o.mode = v;
    else if (k == "--config") o.path = v;
    else if (k == "--out") o.out = v;
    else if (k == "--set") o.sets.push_back(v);
    else if (k == "--envs") o.envs = std::stoi(v);
    else if (k == "--rollouts") o.rollouts = std::stoi(v);
    else if (k == "--held-out") o.held_out = std::stoi(v);
    else if (k == "--epochs") o.epochs = std::stoi(v);
    else throw std::invalid_argument("unknown option " + k +
                                     " (allowed: --mode, --config, --envs, --rollouts, "
                                     "--held-out, --epochs, --out, --set)");
  }
  if (o.mode != "noise" && o.mode != "fit")
    throw std::invalid_argument("--mode \"" + o.mode + "\" (allowed: noise, fit)");
  if (o.path.empty()) throw std::invalid_argument("--config is required");
  if (o.envs == 0) o.envs = o.mode == "noise" ? 16 : 32;
  if (o.rollouts == 0) o.rollouts = o.mode == "noise" ? 1 : 12;
  if (o.envs < 1 || o.rollouts < 1 || o.epochs < 1)
    throw std::invalid_argument("--envs, --rollouts and --epochs must be >= 1");
  if (o.mode == "fit" && (o.held_out < 1 || o.held_out >= o.rollouts))
    throw std::invalid_argument("--held-out must be in [1, --rollouts)");
  return o;
}

proto::Config LoadTeacherConfig(const Options& o) {
  proto::Config config = LoadConfig(o.path, o.sets);
  if (config.learner().imitation_teacher().empty())
    throw std::invalid_argument(o.path + ": learner.imitation_teacher is empty: nothing labels");
  return config;
}

uint64_t WorldSeed(const proto::Config& c) { return c.seed() * 1000003ULL + 17; }

void Progress(const char* what, int k, int n, std::chrono::steady_clock::time_point t0) {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "%s %d/%d, %.0f s, ETA %.0f s\n", what, k, n, s, s / k * (n - k));
}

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

int Noise(const Options& o) {
  const proto::Config a = LoadTeacherConfig(o);
  proto::Config b = a;
  b.mutable_env()->mutable_rollout()->set_seed(a.env().rollout().seed() + 1);
  const int obs_dim = ObsDim(a);
  const int belief_at = BeliefObsOffset(InputGroupsOf(a));
  Learner learner(a, obs_dim);
  const nn::Network& net = learner.network();
  ThreadPool pool(ThreadPool::Resolve(a.learner().threads()));
  SwarmCollector ca(a, o.envs, WorldSeed(a), &pool), cb(b, o.envs, WorldSeed(a), &pool);
  ca.ResetState(net.config());
  cb.ResetState(net.config());
  const int rows = o.envs * a.topology().drones_per_world();
  Rollout ra(a.learner().rollout_steps(), rows, a.learner().seq_len(), obs_dim, net.config());
  Rollout rb = ra;
  std::mt19937_64 ga(a.seed()), gb(a.seed());
  Counts c;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < o.rollouts; ++k) {
    CollectStats sa, sb;
    ca.Collect(net, ga, &ra, &sa);
    cb.Collect(net, gb, &rb, &sb);
    for (int t = 0; t < ra.steps(); ++t)
      if (!std::equal(ra.action(t), ra.action(t) + rows, rb.action(t)))
        throw std::runtime_error("the two collectors flew apart at step " + std::to_string(t) +
                                 ": the labels would not be of the same states");
    Tally(ra, rb, obs_dim, belief_at, &c);
    Progress("rollout", k + 1, o.rollouts, t0);
  }
  const auto share = [](long n, long d) { return d > 0 ? double(n) / double(d) : 0.0; };
  std::printf("config %s, teacher %s, %d envs x %d drones, %d rollouts of %d steps\n",
              o.path.c_str(), a.learner().imitation_teacher().c_str(), o.envs,
              a.topology().drones_per_world(), o.rollouts, ra.steps());
  std::printf("labelled states %ld; the two seeds' labels equal in %.3f\n", c.labelled,
              share(c.equal, c.labelled));
  std::printf("either label not belief's move in %.3f of them; equal there in %.3f\n",
              share(c.off_belief, c.labelled), share(c.off_belief_equal, c.off_belief));
  return 0;
}

// Zero advantages, so that the PPO term of the loss adds nothing: only the
// labels train the network.
void ZeroAdvantages(Rollout* r, const proto::LearnerConfig& l) {
  for (int t = 0; t < r->steps(); ++t)
    for (int i = 0; i < r->rows(); ++i)
      r->reward(t)[i] = 0.f, r->value(t)[i] = 0.f, r->bootstrap_value(t)[i] = 0.f;
  const std::vector<float> last(size_t(r->rows()), 0.f);
  r->ComputeAdvantages(last.data(), l.gamma(), l.gae_lambda());
}

struct Agreement {
  double agree = 0, loss = 0;
  long labelled = 0;
  void Add(const nn::LossStats& s) {
    agree += s.teacher_agreement * s.n_labelled, loss += s.imitation_loss * s.n_labelled;
    labelled += s.n_labelled;
  }
  double share() const { return labelled ? agree / double(labelled) : 0.0; }
  double mean_loss() const { return labelled ? loss / double(labelled) : 0.0; }
};

int Fit(const Options& o) {
  const int envs = o.envs, rollouts = o.rollouts, held_out = o.held_out, epochs = o.epochs;
  const proto::Config config = LoadTeacherConfig(o);
  const proto::LearnerConfig& l = config.learner();
  const int obs_dim = ObsDim(config);
  Learner learner(config, obs_dim);
  ThreadPool pool(ThreadPool::Resolve(l.threads()));
  SwarmCollector collector(config, envs, WorldSeed(config), &pool);
  collector.ResetState(learner.network().config());
  const int rows = envs * config.topology().drones_per_world();
  std::vector<Rollout> data;
  data.reserve(size_t(rollouts));  // no moves: each keeps its buffers
  std::mt19937_64 rng(config.seed());
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < rollouts; ++k) {
    data.emplace_back(l.rollout_steps(), rows, l.seq_len(), obs_dim, learner.network().config());
    CollectStats stats;
    collector.Collect(learner.network(), rng, &data.back(), &stats);
    ZeroAdvantages(&data.back(), l);
    Progress("collected rollout", k + 1, rollouts, t0);
  }
  nn::PpoHyper hyper = UpdateHyper(config, 0);
  hyper.value_coef = 0, hyper.entropy_coef = 0, hyper.normalize_advantage = false;
  hyper.imitation_coef = 1;
  GradientScratch scratch;
  std::vector<float> grad(size_t(learner.network().num_params()));
  const int fitted = rollouts - held_out;
  const auto measure = [&](int from, int to) {
    Agreement a;
    for (int i = from; i < to; ++i)
      for (int k = 0; k < l.minibatches(); ++k)
        a.Add(MinibatchGradient(learner.network(), data[size_t(i)], l, hyper, k, rng, &scratch,
                                grad.data(), &pool));
    return a;
  };
  std::printf("config %s, teacher %s: %d rollouts of %d steps x %d rows (%d fitted, %d held out)\n",
              o.path.c_str(), l.imitation_teacher().c_str(), rollouts, l.rollout_steps(), rows,
              fitted, held_out);
  std::printf("epoch  fitted agreement  held-out agreement  held-out imitation loss\n");
  const auto report = [&](int epoch) {
    const Agreement f = measure(0, fitted), h = measure(fitted, rollouts);
    std::printf("%5d  %16.3f  %18.3f  %23.3f\n", epoch, f.share(), h.share(), h.mean_loss());
    std::fflush(stdout);
  };
  report(0);
  for (int e = 1; e <= epochs; ++e) {
    for (int i = 0; i < fitted; ++i)
      for (int k = 0; k < l.minibatches(); ++k) {
        MinibatchGradient(learner.network(), data[size_t(i)], l, hyper, k, rng, &scratch,
                          grad.data(), &pool);
        learner.Apply(grad.data(), 0);
      }
    report(e);
    Progress("epoch", e, epochs, t0);
  }
  if (!o.out.empty()) {
    learner.SavePolicy(o.out, 0);
    std::printf("fitted policy written to %s\n", o.out.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace uavloc

int main(int argc, char** argv) {
  try {
    const uavloc::Options o = uavloc::Parse(argc, argv);
    return o.mode == "noise" ? uavloc::Noise(o) : uavloc::Fit(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_teacher: %s\n", e.what());
    return 2;
  }
}
