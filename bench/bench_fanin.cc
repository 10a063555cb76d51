// Trainer fan-in: how many agents one trainer serves per round. One process,
// two bus participants: the trainer side does what the DDS trainer does per
// round (publish PolicyWeights, take N gradients, RoundAggregator's weighted
// average, one Adam step of the config's Learner), the agents side answers
// every new version with N full-size gradients (agent ids 0..N-1, one writer,
// one instance per agent; no gradient compute). Per N it prints the round
// time (weights written -> N gradients averaged -> Adam step done), the bytes
// per round, and the CPU the trainer's thread spent per round (take +
// convert + aggregate + Adam; the vendor's receive threads are extra and
// appear in the process CPU column).
// On one host both sides share the cores and the loopback, so the figures are
// an upper bound of the trainer's cost; agents on other hosts only add link
// time. Usage:
//   bench_fanin [--config F] [--agents 1,2,4,...] [--rounds R] [--vendors fastdds,cyclonedds]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "agent/view/drone_view.h"
#include "common/bus/bus.h"
#include "common/node/node_runtime.h"
#include "common/config.h"
#include "trainer/learner.h"
#include "trainer/round_aggregator.h"

namespace uavloc {
namespace {

using Clock = std::chrono::steady_clock;

double CpuSeconds(clockid_t id) {
  timespec ts;
  clock_gettime(id, &ts);
  return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

struct Figures {
  double p50_ms = 0, p99_ms = 0, trainer_cpu_ms = 0, process_cpu_ms = 0, mb = 0;
  bool ok = false;
};

// The agents' side: every PolicyWeights of a new version is answered with
// `n` gradients of that version and round.
void AnswerWeights(bus::Bus* bus, int n, int64_t num_params) {
  auto weights_r = bus->Reader<bus::PolicyWeightsMsg>(bus::Topic::kWeights);
  auto grad_w = bus->Writer<bus::GradientMsg>(bus::Topic::kGradient);
  std::vector<bus::PolicyWeightsMsg> got;
  bus::GradientMsg g;
  g.samples = 128;
  g.grad.assign(size_t(num_params), 1e-4f);
  int64_t answered = -1;
  while (weights_r->WaitAny(bus::Millis(10000))) {
    weights_r->Take(&got, 4);
    for (const bus::PolicyWeightsMsg& w : got) {
      if (w.version <= answered) continue;
      answered = w.version;
      g.policy_version = w.version, g.round = w.round, g.trainer_incarnation = w.incarnation;
      for (int a = 0; a < n; ++a) {
        g.agent_id = a, g.world_id = a / bus::kMaxDrones, g.drone_id = a % bus::kMaxDrones;
        grad_w->Write(g);
      }
    }
  }
}

Figures FanIn(proto::Vendor vendor, int domain, const proto::Config& cfg, int n, int rounds) {
  Figures f;
  Learner learner(cfg, ObsDim(cfg));
  const int64_t num_params = learner.network().num_params();
  RoundAggregator agg(num_params);
  auto trainer_bus = bus::MakeBus(vendor, domain, "fanin_trainer");
  auto agents_bus = bus::MakeBus(vendor, domain, "fanin_agents");
  auto weights_w = trainer_bus->Writer<bus::PolicyWeightsMsg>(bus::Topic::kWeights);
  auto grad_r = trainer_bus->Reader<bus::GradientMsg>(bus::Topic::kGradient);
  std::thread agents(AnswerWeights, agents_bus.get(), n, num_params);
  if (!weights_w->WaitForMatched(1, bus::Millis(10000)) ||
      !grad_r->WaitForMatched(1, bus::Millis(10000))) {
    std::fprintf(stderr, "bench_fanin: trainer and agents did not match within 10 s\n");
    agents_bus->Wake();
    agents.join();
    return f;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // both sides matched
  bus::PolicyWeightsMsg w;
  w.incarnation = 1;
  std::vector<float> avg(static_cast<size_t>(num_params));
  std::vector<bus::GradientMsg> got;
  std::vector<double> ms;
  const int warmup = 3;
  double cpu_t = 0, cpu_p = 0;
  for (int r = 0; r < warmup + rounds; ++r) {
    const double t0c = CpuSeconds(CLOCK_THREAD_CPUTIME_ID), p0c = CpuSeconds(CLOCK_PROCESS_CPUTIME_ID);
    const auto t0 = Clock::now();
    const float* p = learner.network().params();
    w.version = learner.version(), w.round = r;
    w.params.assign(p, p + num_params);
    agg.Begin(w.version, w.round, w.incarnation);
    weights_w->Write(w);
    while (agg.count() < n) {
      if (!grad_r->WaitAny(bus::Millis(10000))) {
        std::fprintf(stderr, "bench_fanin: round %d got %d of %d gradients in 10 s\n", r,
                     agg.count(), n);
        agents_bus->Wake();
        agents.join();
        return f;
      }
      grad_r->Take(&got, 64);
      for (const bus::GradientMsg& g : got) agg.Offer(g);
    }
    agg.Average(avg);
    learner.Apply(avg.data(), 0);
    if (r >= warmup) {
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      cpu_t += CpuSeconds(CLOCK_THREAD_CPUTIME_ID) - t0c;
      cpu_p += CpuSeconds(CLOCK_PROCESS_CPUTIME_ID) - p0c;
    }
  }
  agents_bus->Wake();
  agents.join();
  std::sort(ms.begin(), ms.end());
  auto at = [&](double q) { return ms[std::min(ms.size() - 1, size_t(q * double(ms.size())))]; };
  f.p50_ms = at(0.5), f.p99_ms = at(0.99);
  f.trainer_cpu_ms = 1000 * cpu_t / rounds, f.process_cpu_ms = 1000 * cpu_p / rounds;
  f.mb = double(n + 1) * double(num_params) * 4 / 1e6;
  f.ok = true;
  return f;
}

}  // namespace
}  // namespace uavloc

int main(int argc, char** argv) {
  using namespace uavloc;
  std::string config_path = "deploy/configs/two_drones.textproto";
  std::vector<int> agents = {1, 2, 4, 8, 16, 32, 64};
  std::vector<std::string> vendors = {"fastdds", "cyclonedds"};
  int rounds = 20;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--config") && i + 1 < argc) config_path = argv[++i];
    else if (!std::strcmp(argv[i], "--agents") && i + 1 < argc) {
      agents.clear();
      for (const std::string& n : SplitCommas(argv[++i])) agents.push_back(std::atoi(n.c_str()));
    }
    else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc) rounds = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--vendors") && i + 1 < argc) vendors = SplitCommas(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: bench_fanin [--config F] [--agents 1,2,4,...] [--rounds R] "
                   "[--vendors fastdds,cyclonedds,inproc]\n");
      return 2;
    }
  }
  for (int n : agents)
    if (n < 1 || n > 255) {
      std::fprintf(stderr, "bench_fanin: --agents %d out of range (allowed: 1..255)\n", n);
      return 2;
    }
  try {
    const proto::Config cfg = LoadConfig(config_path, {});
    const int domain = 1 + int(uint32_t(getpid()) % 200u);
    std::printf("trainer fan-in, %s (%d rounds per row, domain %d)\n", config_path.c_str(), rounds,
                domain);
    std::printf("%-11s %6s %9s %9s %10s %13s %13s\n", "vendor", "agents", "round p50", "p99",
                "MB/round", "trainer CPU", "process CPU");
    for (const std::string& v : vendors) {
      const proto::Vendor vendor = node::ParseVendor(v);  // throws naming the allowed ones
      if (!bus::VendorAvailable(vendor)) {
        std::fprintf(stderr, "bench_fanin: vendor %s is not built in\n", v.c_str());
        return 2;
      }
      for (int n : agents) {
        const Figures f = FanIn(vendor, domain, cfg, n, rounds);
        if (!f.ok) return 1;
        std::printf("%-11s %6d %7.1f ms %6.1f ms %10.1f %10.1f ms %10.1f ms\n", v.c_str(), n,
                    f.p50_ms, f.p99_ms, f.mb, f.trainer_cpu_ms, f.process_cpu_ms);
        std::fflush(stdout);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_fanin: %s\n", e.what());
    return 1;
  }
  return 0;
}
