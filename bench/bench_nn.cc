// Network and recurrent-PPO maths throughput (DESIGN.md §3, default config:
// obs 17, LSTM 256, heads 64): the batched rollout step (B = 64 envs) and
// forward + backward of ComputePpoGradient on minibatches of n_seq sequences
// of L = 32 steps, plus one Adam step. Reports time per call, samples/s,
// achieved GFLOP/s (2*m*n*k per matrix product, elementwise work not counted)
// and, per call after warm-up, heap allocations (malloc calls, counted by
// interposing malloc in this binary) and minor page faults. The machine's peak
// is estimated from /proc/cpuinfo; the assumption is printed first.
//   build-*/bench/bench_nn [--benchmark_filter=...]  (-DUAVLOC_NATIVE=ON for AVX2/AVX-512)
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

#include "common/nn/adam.h"
#include "common/nn/ppo_loss.h"

extern "C" void* __libc_malloc(size_t n);
namespace {
std::atomic<int64_t> g_mallocs{0};
}  // namespace
// Every malloc of the process (Eigen's buffers included) passes here.
extern "C" void* malloc(size_t n) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}

namespace uavloc::nn {
namespace {

constexpr int kObs = 17, kLen = 32, kEnvs = 64;

int64_t MinorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// FLOPs of the matrix products per sample, forward and backward.
double DenseFlops(double in, double out) { return 2 * in * out; }
double ForwardFlops(const NetConfig& c) {
  const double h = c.lstm_hidden, hh = c.head_hidden, in = c.recurrent ? h : c.obs_dim;
  const double lstm = DenseFlops(c.obs_dim, 4 * h) + DenseFlops(h, 4 * h);
  const double heads = 2 * DenseFlops(in, hh) + 2 * DenseFlops(hh, hh) + DenseFlops(hh, c.actions) +
                       DenseFlops(hh, 1);
  return (c.recurrent ? lstm : 0) * (c.separate_critic_lstm ? 2 : 1) + heads;
}
double BackwardFlops(const NetConfig& c) {
  const double h = c.lstm_hidden, hh = c.head_hidden, in = c.recurrent ? h : c.obs_dim;
  // Weight gradients of every layer; input gradients of all but the first
  // layer (the observation needs none); the LSTM also propagates through W_hh.
  const double lstm = DenseFlops(c.obs_dim, 4 * h) + 2 * DenseFlops(h, 4 * h);
  const double heads = 2 * DenseFlops(in, hh) * (c.recurrent ? 2 : 1) + 2 * 2 * DenseFlops(hh, hh) +
                       2 * (DenseFlops(hh, c.actions) + DenseFlops(hh, 1));
  return (c.recurrent ? lstm : 0) * (c.separate_critic_lstm ? 2 : 1) + heads;
}

NetConfig Variant(int v) {
  NetConfig c{.obs_dim = kObs};
  c.recurrent = v != 2;
  c.separate_critic_lstm = v == 1;
  return c;
}
const char* VariantName(int v) { return v == 0 ? "shared" : v == 1 ? "separate" : "ff"; }

// Per-call allocation and page-fault counters over the timed loop.
struct Counters {
  int64_t mallocs = g_mallocs.load(), faults = MinorFaults();
  void Report(benchmark::State& state) const {
    const double n = static_cast<double>(state.iterations());
    state.counters["mallocs/call"] = double(g_mallocs.load() - mallocs) / n;
    state.counters["faults/call"] = double(MinorFaults() - faults) / n;
  }
};

void BM_RolloutStep(benchmark::State& state) {
  const NetConfig config = Variant(static_cast<int>(state.range(0)));
  Network net(config);
  std::mt19937_64 rng(1);
  net.Init(&rng);
  RecurrentState hidden;
  hidden.Resize(config, kEnvs);
  const Eigen::MatrixXf obs = Eigen::MatrixXf::Random(kEnvs, kObs);
  Eigen::MatrixXf logits;
  Eigen::VectorXf values;
  net.Step(obs, &hidden, &logits, &values);  // warm-up: sizes the workspace
  const Counters counters;
  for (auto _ : state) {
    net.Step(obs, &hidden, &logits, &values);
    benchmark::DoNotOptimize(logits.data());
  }
  counters.Report(state);
  state.SetItemsProcessed(state.iterations() * kEnvs);
  state.counters["GFLOP/s"] = benchmark::Counter(ForwardFlops(config) * kEnvs * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(VariantName(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_RolloutStep)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_PpoGradient(benchmark::State& state) {
  const int n_seq = static_cast<int>(state.range(0));
  const NetConfig config = Variant(static_cast<int>(state.range(1)));
  Network net(config);
  std::mt19937_64 rng(2);
  net.Init(&rng);
  SequenceBatch b;
  b.Resize(config, n_seq, kLen);
  b.obs.setRandom();
  b.mask.setOnes();
  b.mask.tail(n_seq).setZero();  // some padding
  for (int i = 0; i < b.rows(); ++i) {
    b.actions(i) = i % config.actions;
    b.episode_start(i) = i % 997 == 0;
  }
  b.old_logp.setConstant(-2.0f);
  b.advantages.setRandom();
  b.returns.setRandom();
  PpoWorkspace ws;
  Eigen::VectorXf grad(net.num_params());
  ComputePpoGradient(net, b, PpoHyper{}, &ws, grad.data());  // warm-up
  const Counters counters;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ComputePpoGradient(net, b, PpoHyper{}, &ws, grad.data()));
  }
  counters.Report(state);
  const double samples = double(n_seq) * kLen;
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * samples));
  state.counters["GFLOP/s"] =
      benchmark::Counter((ForwardFlops(config) + BackwardFlops(config)) * samples * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(VariantName(static_cast<int>(state.range(1))));
}
BENCHMARK(BM_PpoGradient)
    ->Args({64, 0})
    ->Args({128, 0})
    ->Args({256, 0})
    ->Args({64, 1})
    ->Args({64, 2})
    ->Unit(benchmark::kMillisecond);

void BM_AdamStep(benchmark::State& state) {
  Network net({.obs_dim = kObs});
  Adam adam(net.num_params());
  Eigen::VectorXf grad = Eigen::VectorXf::Random(net.num_params());
  for (auto _ : state) {
    ClipGradNorm(grad.data(), grad.size(), 0.5f);
    adam.Step(net.params(), grad.data(), 3e-4f);
  }
  state.SetItemsProcessed(state.iterations() * net.num_params());
}
BENCHMARK(BM_AdamStep)->Unit(benchmark::kMicrosecond);

// Core clock measured with a chain of dependent integer adds (one per cycle
// on every x86 core of the last decade); best of 5 runs of 8e7 adds. A VM may
// report only the nominal clock in /proc/cpuinfo.
double MeasuredGhz() {
#if defined(__x86_64__)
  double best = 0;
  for (int run = 0; run < 5; ++run) {
    uint64_t x = 0;
    const int64_t iters = 10'000'000;
    const auto t0 = std::chrono::steady_clock::now();
    for (int64_t i = 0; i < iters; ++i) {
      asm volatile(
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
          "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0"
          : "+r"(x));
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::max(best, 8.0 * iters / s * 1e-9);
  }
  return best;
#else
  return 0;
#endif
}

// Peak single-precision FLOP/s = cores x clock x FLOP/cycle, assuming two
// vector FMA pipes per core (or, without FMA, two mul + two add pipes), as on
// Zen 4/5 and recent Intel cores: FLOP/cycle = 2 pipes x 2 x float lanes.
// Zen 4 runs 512-bit ops in two halves, so there the AVX-512 figure halves.
void PrintPeak() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model, flags;
  int cores = 0;
  double mhz = 0;
  while (std::getline(cpuinfo, line)) {
    const size_t colon = line.find(':');
    const std::string value = colon == std::string::npos ? "" : line.substr(colon + 1);
    if (line.rfind("processor", 0) == 0) ++cores;
    if (line.rfind("model name", 0) == 0) model = value;
    if (line.rfind("cpu MHz", 0) == 0) mhz = std::atof(value.c_str());
    if (line.rfind("flags", 0) == 0) flags = value + " ";
  }
  const bool avx512 = flags.find(" avx512f ") != std::string::npos;
  const bool avx2 =
      flags.find(" avx2 ") != std::string::npos && flags.find(" fma ") != std::string::npos;
  const int machine_lanes = avx512 ? 16 : avx2 ? 8 : 4;
#if defined(__AVX512F__)
  const int build_lanes = 16;
  const char* isa = "AVX-512";
#elif defined(__AVX2__) && defined(__FMA__)
  const int build_lanes = 8;
  const char* isa = "AVX2+FMA";
#else
  const int build_lanes = 4;
  const char* isa = "SSE2 (portable)";
#endif
  const double ghz = std::max(MeasuredGhz(), mhz * 1e-3);
  const double per_lane = ghz * 2 * 2;  // GHz x pipes x (mul + add)
  std::printf("cpu:%s, %d cores, /proc/cpuinfo %.0f MHz, measured %.2f GHz\n", model.c_str(), cores,
              mhz, ghz);
  std::printf("peak estimate = cores x %.2f GHz x 2 FMA pipes x 2 FLOP x float lanes\n", ghz);
  std::printf("  this build (%s, %d lanes): %.0f GFLOP/s per core, %.0f all cores\n", isa,
              build_lanes, per_lane * build_lanes, per_lane * build_lanes * cores);
  std::printf("  machine's best ISA (%d lanes): %.0f GFLOP/s per core, %.0f all cores\n",
              machine_lanes, per_lane * machine_lanes, per_lane * machine_lanes * cores);
  std::printf("Eigen %d.%d.%d, %d thread(s): figures are one core, rates per CPU second\n",
              EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, Eigen::nbThreads());
}

}  // namespace
}  // namespace uavloc::nn

int main(int argc, char** argv) {
  uavloc::nn::PrintPeak();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
