// End-to-end training throughput (rollout + update) of the in-process trainer
// for a config, for one or more thread counts in one run, side by side: env
// steps per second of wall time and per CPU second (all threads), the time
// split, and a hash of the parameters after the run — equal for every thread
// count, since results do not depend on it (learner.threads). --rounds R
// repeats the thread list R times, interleaved (1, 2, 1, 2, ...), and prints
// medians: on a machine shared with other work single runs scatter. Usage:
//   bench_train [--config F] [--updates N] [--threads 1,2] [--rounds R] [--set k=v]...
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "common/config.h"
#include "common/thread_pool.h"
#include "trainer/ppo_trainer.h"

namespace {
double CpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}
long PeakRssKb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  return -1;
}
std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five;
  in >> one >> five;
  return one + " (1 min), " + five + " (5 min)";
}
// FNV-1a over the parameters' bytes: equal hashes = bit-identical weights.
uint64_t Hash(const uavloc::nn::Network& net) {
  uint64_t h = 1469598103934665603ULL;
  const auto* p = reinterpret_cast<const unsigned char*>(net.params());
  for (size_t i = 0; i < size_t(net.num_params()) * sizeof(float); ++i) h = (h ^ p[i]) * 1099511628211ULL;
  return h;
}

struct Result {
  int threads = 0;
  double steps_per_s = 0, steps_per_cpu_s = 0, collect_share = 0;
  uint64_t hash = 0;
};

Result Measure(const uavloc::proto::Config& config, int updates) {
  uavloc::PpoTrainer trainer(config, "");
  trainer.Update();  // warm-up: buffers sized, first episodes started
  double collect = 0, optimise = 0;
  const int64_t s0 = trainer.env_steps();
  const double c0 = CpuSeconds();
  const auto w0 = std::chrono::steady_clock::now();
  for (int u = 0; u < updates; ++u) {
    const auto st = trainer.Update();
    collect += st.seconds_collect;
    optimise += st.seconds_optimise;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double steps = double(trainer.env_steps() - s0);
  return {uavloc::ThreadPool::Resolve(config.learner().threads()), steps / wall,
          steps / (CpuSeconds() - c0), collect / (collect + optimise), Hash(trainer.network())};
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}
}  // namespace

int main(int argc, char** argv) {
  std::string config_path, thread_list = "1";
  int updates = 5, rounds = 1;
  std::vector<std::string> overrides = {"eval.every_env_steps=0", "logging.quiet=true",
                                        "logging.checkpoint_every_env_steps=0",
                                        "eval.max_scenarios=1", "logging.run_dir=/tmp/uavloc_bench"};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--config") && i + 1 < argc) config_path = argv[++i];
    else if (!std::strcmp(argv[i], "--updates") && i + 1 < argc) updates = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) thread_list = argv[++i];
    else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc) rounds = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--set") && i + 1 < argc) overrides.push_back(argv[++i]);
    else {
      std::cerr << "usage: bench_train [--config F] [--updates N] [--threads 1,2] [--rounds R] "
                   "[--set k=v]...\n";
      return 2;
    }
  }
  try {
    const std::string load = LoadAverage();  // other work on the machine skews the rates
    std::vector<std::string> counts;
    std::stringstream list(thread_list);
    for (std::string t; std::getline(list, t, ',');) counts.push_back(t);
    std::vector<std::vector<Result>> runs(counts.size());
    uavloc::proto::Config config;
    for (int round = 0; round < rounds; ++round) {
      for (size_t i = 0; i < counts.size(); ++i) {
        std::vector<std::string> o = overrides;
        o.push_back("learner.threads=" + counts[i]);
        config = uavloc::LoadConfig(config_path, o);
        runs[i].push_back(Measure(config, updates));
      }
    }
    std::printf("config %s: %d updates x %d env steps per run, parallel_parts %d, %s\n",
                config_path.empty() ? "<defaults>" : config_path.c_str(), updates,
                config.learner().rollout_steps() * config.topology().worlds() *
                    config.topology().envs_per_world(),
                config.learner().parallel_parts(),
                rounds > 1 ? ("medians of " + std::to_string(rounds) + " interleaved rounds").c_str()
                           : "one run each");
    std::printf("load average before: %s, after: %s\n", load.c_str(), LoadAverage().c_str());
    std::printf("threads  env steps/s  per CPU second  collect %%  speed-up  parameters hash\n");
    double base = 0;
    for (const std::vector<Result>& r : runs) {
      std::vector<double> rate, cpu, collect;
      bool same = true;
      for (const Result& x : r) {
        rate.push_back(x.steps_per_s), cpu.push_back(x.steps_per_cpu_s);
        collect.push_back(x.collect_share);
        same = same && x.hash == runs[0][0].hash;
      }
      if (base == 0) base = Median(rate);
      std::printf("%7d  %11.0f  %14.0f  %8.1f%%  %7.2fx  %016llx%s\n", r[0].threads, Median(rate),
                  Median(cpu), 100 * Median(collect), Median(rate) / base,
                  (unsigned long long)r[0].hash, same ? "" : "  DIFFERS");
    }
    std::printf("peak RSS %.1f MB\n", PeakRssKb() / 1024.0);
  } catch (const std::exception& e) {
    std::cerr << "bench_train: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
