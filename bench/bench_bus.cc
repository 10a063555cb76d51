// Round-trip latency of the bus backends, in one process (two participants,
// an echo thread on the second):
//   - Observation -> Action ping-pong for B = 1 and B = 64 envs (one world tick
//     of the DDS runtime, without the simulation and the policy);
//   - PolicyWeights (1.2 MB) -> Gradient (1.2 MB) (one trainer round, without
//     the learning).
// Each figure includes conversion and validation on both sides. Prints p50 / p99
// per backend (inproc, fastdds, cyclonedds, and Fast DDS <-> Cyclone).
// Usage: bench_bus [iterations of the B = 1 ping-pong, default 2000]
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "common/bus/bus.h"

namespace uavloc::bus {
namespace {

using Clock = std::chrono::steady_clock;

struct Stats {
  double p50_us = 0, p99_us = 0;
};

Stats Percentiles(std::vector<double> us) {
  std::sort(us.begin(), us.end());
  auto at = [&](double q) { return us[std::min(us.size() - 1, size_t(q * double(us.size())))]; };
  return {at(0.50), at(0.99)};
}

ObservationMsg MakeObservation(int envs) {
  ObservationMsg m;
  m.reading.resize(size_t(envs));
  for (SensorReading& r : m.reading) {
    r.map_rows = 40;
    r.map_cols = 40;
    r.signal = 0.25f;
  }
  return m;
}

// Ping (A, written by `a`) -> echo of B (written by `b`'s thread) -> back.
// `make_reply` turns a received ping into the reply; `tick_of_b` reads the
// sequence number out of a reply, `set_tick` writes it into the ping.
template <class A, class B, class MakeReply, class TickOfB, class SetTick>
Stats RoundTrips(Bus* a, Bus* b, Topic ping_topic, Topic pong_topic, A ping, int iters,
                 MakeReply make_reply, TickOfB tick_of_b, SetTick set_tick) {
  auto ping_w = a->Writer<A>(ping_topic);
  auto pong_r = a->Reader<B>(pong_topic);
  auto ping_r = b->Reader<A>(ping_topic);
  auto pong_w = b->Writer<B>(pong_topic);
  const Millis match(10000);
  if (!ping_w->WaitForMatched(1, match) || !pong_w->WaitForMatched(1, match) ||
      !ping_r->WaitForMatched(1, match) || !pong_r->WaitForMatched(1, match)) {
    std::fprintf(stderr, "bench_bus: endpoints did not match\n");
    std::exit(1);
  }
  std::thread echo([&] {
    std::vector<A> in;
    B reply{};
    while (ping_r->WaitAny(Millis(5000))) {
      ping_r->Take(&in, 16);
      for (const A& m : in) {
        make_reply(m, &reply);
        pong_w->Write(reply);
      }
    }
  });
  const int warmup = std::max(10, iters / 10);
  std::vector<double> us;
  std::vector<B> got;
  for (int i = 0; i < warmup + iters; ++i) {
    set_tick(&ping, i);
    const auto t0 = Clock::now();
    ping_w->Write(ping);
    bool back = false;
    while (!back && pong_r->WaitAny(Millis(5000))) {
      pong_r->Take(&got, 16);
      for (const B& m : got) back |= tick_of_b(m) == i;
    }
    if (!back) {
      std::fprintf(stderr, "bench_bus: reply %d lost\n", i);
      std::exit(1);
    }
    if (i >= warmup)
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  b->Wake();  // the echo's WaitAny returns false
  echo.join();
  return Percentiles(us);
}

Stats LockStep(Bus* world, Bus* agent, int envs, int iters) {
  return RoundTrips<ObservationMsg, ActionMsg>(
      world, agent, Topic::kObservation, Topic::kAction, MakeObservation(envs), iters,
      [](const ObservationMsg& o, ActionMsg* a) {
        a->tick = o.tick;
        a->actions.assign(o.reading.size(), 3);
      },
      [](const ActionMsg& a) { return a.tick; }, [](ObservationMsg* o, int t) { o->tick = t; });
}

Stats WeightsRound(Bus* trainer, Bus* agent, int iters) {
  PolicyWeightsMsg w;
  w.params.assign(300000, 0.01f);  // 1.2 MB, the LSTM-256 policy's size
  return RoundTrips<PolicyWeightsMsg, GradientMsg>(
      trainer, agent, Topic::kWeights, Topic::kGradient, w, iters,
      [](const PolicyWeightsMsg& p, GradientMsg* g) {
        g->round = p.version;
        g->policy_version = p.version;
        g->samples = 128;
        g->grad.assign(p.params.size(), 0.02f);
      },
      [](const GradientMsg& g) { return g.round; },
      [](PolicyWeightsMsg* p, int t) { p->version = t; });
}

void Run(const char* label, proto::Vendor va, proto::Vendor vb, int domain, int iters) {
  if (!VendorAvailable(va) || !VendorAvailable(vb)) return;
  auto a = MakeBus(va, domain, "bench_a");
  auto b = MakeBus(vb, domain, "bench_b");
  const Stats b1 = LockStep(a.get(), b.get(), 1, iters);
  a = MakeBus(va, domain, "bench_a");  // fresh participants: Wake() is sticky
  b = MakeBus(vb, domain, "bench_b");
  const Stats b64 = LockStep(a.get(), b.get(), 64, iters);
  a = MakeBus(va, domain, "bench_a");
  b = MakeBus(vb, domain, "bench_b");
  const Stats big = WeightsRound(a.get(), b.get(), std::max(20, iters / 20));
  std::printf("%-22s %9.1f %9.1f   %9.1f %9.1f   %9.1f %9.1f\n", label, b1.p50_us, b1.p99_us,
              b64.p50_us, b64.p99_us, big.p50_us, big.p99_us);
  std::fflush(stdout);
}

}  // namespace
}  // namespace uavloc::bus

int main(int argc, char** argv) {
  using namespace uavloc;
  const int iters = argc > 1 ? std::max(20, std::atoi(argv[1])) : 2000;
  const int domain = 1 + int(uint32_t(getpid()) % 200u);
  std::printf("bus round trips, microseconds (domain %d, %d iterations; weights %d)\n", domain,
              iters, std::max(20, iters / 20));
  std::printf("%-22s %9s %9s   %9s %9s   %9s %9s\n", "backend", "B=1 p50", "p99", "B=64 p50", "p99",
              "1.2MB p50", "p99");
  bus::Run("inproc", proto::INPROC, proto::INPROC, domain, iters);
  bus::Run("fastdds", proto::FASTDDS, proto::FASTDDS, domain, iters);
  bus::Run("cyclonedds", proto::CYCLONEDDS, proto::CYCLONEDDS, domain, iters);
  bus::Run("fastdds -> cyclonedds", proto::FASTDDS, proto::CYCLONEDDS, domain, iters);
  return 0;
}
