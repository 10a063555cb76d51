// End-to-end training throughput (rollout + update) of the in-process trainer
// for a config: env steps per second of wall time and per CPU second, the time
// split, and the process's peak RSS. Usage:
//   bench_train [--config F] [--updates N] [--set k=v]...
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "common/config.h"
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
}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  int updates = 5;
  std::vector<std::string> overrides = {"eval.every_env_steps=0", "logging.quiet=true",
                                        "logging.checkpoint_every_env_steps=0",
                                        "eval.max_scenarios=1", "logging.run_dir=/tmp/uavloc_bench"};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--config") && i + 1 < argc) config_path = argv[++i];
    else if (!std::strcmp(argv[i], "--updates") && i + 1 < argc) updates = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--set") && i + 1 < argc) overrides.push_back(argv[++i]);
    else {
      std::cerr << "usage: bench_train [--config F] [--updates N] [--set k=v]...\n";
      return 2;
    }
  }
  try {
    const uavloc::proto::Config config = uavloc::LoadConfig(config_path, overrides);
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
    const double cpu = CpuSeconds() - c0;
    const double steps = double(trainer.env_steps() - s0);
    std::printf("config %s: %d updates, %.0f env steps\n",
                config_path.empty() ? "<defaults>" : config_path.c_str(), updates, steps);
    std::printf("  %.0f env steps/s (wall)   %.0f env steps/s per CPU second\n", steps / wall,
                steps / cpu);
    std::printf("  collect %.1f%%  optimise %.1f%%   peak RSS %.1f MB\n",
                100 * collect / (collect + optimise), 100 * optimise / (collect + optimise),
                PeakRssKb() / 1024.0);
  } catch (const std::exception& e) {
    std::cerr << "bench_train: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
