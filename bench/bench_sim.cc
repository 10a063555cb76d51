// Simulator throughput: World::Step + DroneView reward and observation (and,
// with several drones, the in-process MapDelta exchange) on a 32x32 room map,
// random actions that avoid sensed obstacles; and VecWorld::Step over 64 envs.
// BM_SimStep's second argument picks the observation: 0 DESIGN's inputs,
// 1 + coverage inputs, 2 + coverage and belief inputs (agent/view/drone_view.h).
// Reports drone-steps per second (CPU time) and heap allocations per swarm
// step (counted by replacing operator new in this binary only).
// Target: >= 5 M drone-steps/s on one core for one drone.
//   build-*/bench/bench_sim [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "agent/view/drone_view.h"
#include "common/map/map_io.h"
#include "world/vec_world.h"
#include "world/world.h"

namespace {
std::atomic<int64_t> g_allocs{0};
}  // namespace

// GCC 12 sees malloc/free behind a replaced operator new/delete and warns of a
// mismatch that is not one (both sides are ours).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

namespace uavloc {
namespace {

// A 32x32 floor: outer wall, a 4x4 grid of rooms (7 cells across, 1-cell
// walls) with a 2-cell doorway in every interior wall segment.
Scenario RoomMap() {
  std::vector<std::string> rows(32, std::string(32, '.'));
  for (int i = 0; i < 32; ++i) {
    for (int j = 0; j < 32; ++j) {
      const bool wall = i == 0 || j == 0 || i == 31 || j == 31 ||
                        (i % 8 == 0 && j % 8 != 3 && j % 8 != 4) ||
                        (j % 8 == 0 && i % 8 != 3 && i % 8 != 4);
      if (wall) rows[size_t(i)][size_t(j)] = '#';
    }
  }
  Scenario s;
  s.name = s.layout = "rooms32";
  s.grid = ParseLayoutRows(rows, "rooms32");
  s.target = {27, 27};
  for (int d = 0; d < 8; ++d) s.starts.push_back({2 + d / 4, 2 + d % 4});
  ValidateScenario(s, "rooms32");
  return s;
}

// xorshift64*: cheap enough not to dominate the measurement.
struct FastRng {
  uint64_t s = 0x9E3779B97F4A7C15ull;
  uint32_t Next() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return uint32_t((s * 0x2545F4914F6CDD1Dull) >> 32);
  }
};

// A random move that neither hits a sensed obstacle nor squeezes diagonally.
int SafeAction(const SensorReading& r, FastRng& rng) {
  int ok[kNumActions], n = 0;
  for (int a = 0; a < kNumActions; ++a) {
    if (r.obstacle[size_t(a)]) continue;
    if (IsDiagonal(a) && r.obstacle[size_t(a - 1)] && r.obstacle[size_t((a + 1) % kNumActions)]) {
      continue;
    }
    ok[n++] = a;
  }
  return n ? ok[rng.Next() % uint32_t(n)] : 0;
}

void BM_SimStep(benchmark::State& state) {
  const int64_t setup_before = g_allocs.load();
  const int drones = int(state.range(0));
  const Scenario scenario = RoomMap();
  proto::EnvConfig env;
  env.set_coverage_inputs(state.range(1) >= 1);
  env.set_belief_inputs(state.range(1) >= 2);
  World world(env);
  std::vector<DroneView> views(size_t(drones), DroneView(env, drones > 1));
  const size_t obs_dim = size_t(views[0].obs_dim());
  std::vector<int> actions(size_t(drones), 0);
  std::vector<float> obs(size_t(drones) * obs_dim);
  MapDelta delta;
  delta.cell.reserve(4096);
  delta.visits.reserve(4096);
  delta.obstacle.reserve(4096);
  FastRng rng;
  int64_t episode = 0;
  auto reset = [&] {
    world.Reset(scenario, drones, episode++);
    for (int d = 0; d < drones; ++d)
      views[size_t(d)].OnReset(world.readings()[size_t(d)], drones, d);
  };
  reset();
  // Proves the counting operator new is live (setup does allocate).
  state.counters["setup_allocs"] = double(g_allocs.load() - setup_before);
  float reward_sum = 0;
  int64_t steps = 0, episodes = 0, allocs_in_loop = 0;
  for (auto _ : state) {
    const int64_t before = g_allocs.load(std::memory_order_relaxed);
    for (int d = 0; d < drones; ++d)
      actions[size_t(d)] = SafeAction(world.readings()[size_t(d)], rng);
    world.Step(actions);
    for (int d = 0; d < drones; ++d)
      reward_sum += views[size_t(d)].OnStep(world.readings()[size_t(d)]);
    if (drones > 1) {  // every drone's changes reach every other replica
      for (int d = 0; d < drones; ++d) {
        views[size_t(d)].replica().TakeDelta(&delta, false);
        for (int p = 0; p < drones; ++p) {
          if (p != d) views[size_t(p)].replica().Merge(delta);
        }
      }
    }
    for (int d = 0; d < drones; ++d) {
      views[size_t(d)].Observe(world.readings()[size_t(d)],
                               std::span<float>(obs).subspan(size_t(d) * obs_dim, obs_dim));
    }
    benchmark::DoNotOptimize(obs.data());
    allocs_in_loop += g_allocs.load(std::memory_order_relaxed) - before;
    ++steps;
    if (world.done()) {
      ++episodes;
      reset();
    }
  }
  benchmark::DoNotOptimize(reward_sum);
  state.counters["drone_steps/s"] =
      benchmark::Counter(double(steps) * drones, benchmark::Counter::kIsRate);
  state.counters["allocs/step"] = double(allocs_in_loop) / double(std::max<int64_t>(steps, 1));
  state.counters["steps/episode"] = double(steps) / double(std::max<int64_t>(episodes, 1));
}
BENCHMARK(BM_SimStep)
    ->ArgNames({"drones", "inputs"})
    ->Args({1, 0})->Args({2, 0})->Args({4, 0})->Args({8, 0})
    ->Args({1, 1})->Args({2, 1})->Args({1, 2})->Args({2, 2})
    ->MinTime(0.5);

// The same scenario for every episode (a generated source is measured elsewhere).
class FixedSource : public ScenarioSource {
 public:
  const Scenario& Next(int, int, std::mt19937_64&) override { return scenario_; }

 private:
  Scenario scenario_ = RoomMap();
};

// VecWorld over 64 envs (the default B), simulator only, auto-reset included.
void BM_VecWorldStep(benchmark::State& state) {
  const int drones = int(state.range(0)), envs = 64;
  VecWorld vw(proto::EnvConfig{}, envs, drones, 1, std::make_unique<FixedSource>());
  vw.ResetAll();
  std::vector<int> actions(size_t(envs) * size_t(drones));
  FastRng rng;
  int64_t steps = 0, allocs = 0, finished = 0;
  for (auto _ : state) {
    for (int e = 0; e < envs; ++e) {
      for (int d = 0; d < drones; ++d) {
        actions[size_t(e * drones + d)] = SafeAction(vw.Current(e, d), rng);
      }
    }
    const int64_t before = g_allocs.load(std::memory_order_relaxed);
    vw.Step(actions);
    allocs += g_allocs.load(std::memory_order_relaxed) - before;
    finished += int64_t(vw.finished().size());
    ++steps;
  }
  state.counters["drone_steps/s"] =
      benchmark::Counter(double(steps) * envs * drones, benchmark::Counter::kIsRate);
  state.counters["allocs/step"] = double(allocs) / double(std::max<int64_t>(steps, 1));
  state.counters["episodes"] = double(finished);
}
BENCHMARK(BM_VecWorldStep)->Arg(1)->Arg(4)->MinTime(0.5);

}  // namespace
}  // namespace uavloc

BENCHMARK_MAIN();
