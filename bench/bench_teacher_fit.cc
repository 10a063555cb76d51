// Can the network learn its `rollout` teacher's move when labels are
// plentiful? In training each rollout's labels are used for a few passes and
// dropped. Here --rollouts rollouts are collected once (the config's
// learner.init_policy flies, widened to the config's inputs; the teacher
// learner.imitation_teacher labels, as in training), then a copy of the
// network is fitted to the labels alone (the imitation loss: no PPO, value
// or entropy term) for --epochs passes over all but the last --held-out
// rollouts. After each pass it prints the agreement with the teacher on the
// fitted rollouts and on the held-out ones: whether the students' 62-78 %
// is a shortage of labels or a limit of the network (issue 27,
// docs/rollout-passes.md, ninth pass). With --out, writes the fitted policy
// for `uavloc eval --policy`.
//   build/bench/bench_teacher_fit --config C [--envs 32] [--rollouts 12]
//       [--held-out 2] [--epochs 30] [--out P] [--set F=V]...
// Progress goes to stderr.
#include <chrono>
#include <cstdio>
#include <cstring>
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

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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

int Run(int argc, char** argv) {
  std::string path, out;
  std::vector<std::string> sets;
  int envs = 32, rollouts = 12, held_out = 2, epochs = 30;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string o = argv[i], v = argv[i + 1];
    if (o == "--config") path = v;
    else if (o == "--out") out = v;
    else if (o == "--set") sets.push_back(v);
    else if (o == "--envs") envs = std::stoi(v);
    else if (o == "--rollouts") rollouts = std::stoi(v);
    else if (o == "--held-out") held_out = std::stoi(v);
    else if (o == "--epochs") epochs = std::stoi(v);
    else throw std::invalid_argument("unknown option " + o +
                                     " (allowed: --config, --envs, --rollouts, --held-out, "
                                     "--epochs, --out, --set)");
  }
  if (path.empty()) throw std::invalid_argument("--config is required");
  if (envs < 1 || epochs < 1 || held_out < 1 || rollouts <= held_out)
    throw std::invalid_argument("need --envs >= 1, --epochs >= 1, 1 <= --held-out < --rollouts");
  const proto::Config config = LoadConfig(path, sets);
  const proto::LearnerConfig& l = config.learner();
  if (l.imitation_teacher().empty())
    throw std::invalid_argument(path + ": learner.imitation_teacher is empty: nothing labels");
  const int obs_dim = ObsDim(config);
  Learner learner(config, obs_dim);
  ThreadPool pool(ThreadPool::Resolve(l.threads()));
  SwarmCollector collector(config, envs, config.seed() * 1000003ULL + 17, &pool);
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
    const double s = Since(t0);
    std::fprintf(stderr, "collected %d/%d rollouts, %.0f s, ETA %.0f s\n", k + 1, rollouts, s,
                 s / (k + 1) * (rollouts - k - 1));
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
              path.c_str(), l.imitation_teacher().c_str(), rollouts, l.rollout_steps(), rows,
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
    std::fprintf(stderr, "epoch %d/%d, %.0f s\n", e, epochs, Since(t0));
  }
  if (!out.empty()) {
    learner.SavePolicy(out, 0);
    std::printf("fitted policy written to %s\n", out.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace uavloc

int main(int argc, char** argv) {
  try {
    return uavloc::Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_teacher_fit: %s\n", e.what());
    return 2;
  }
}
