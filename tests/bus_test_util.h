// Helpers shared by the bus tests: valid sample messages, per-test DDS domain
// ids, blocking takes with a deadline and a thread counter.
#pragma once

#include <dirent.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <vector>

#include "common/bus/bus.h"

namespace uavloc::bus::testing {

// A domain id in [1, 200], different for each call in this process and
// (usually) from other test processes running in parallel (ctest -j), so DDS
// tests do not cross-talk.
inline int FreshDomain() {
  static std::atomic<int> calls{0};
  const int n = calls.fetch_add(1);
  return 1 + int((uint32_t(getpid()) * 2654435761u + uint32_t(n) * 7919u) % 200u);
}

inline SensorReading Reading(int env, int64_t episode, float signal) {
  SensorReading r;
  r.position = {env % 5, 2};
  r.obstacle = {1, 0, 0, 0, 0, 0, 0, 1};
  r.signal = signal;
  r.step = 3;
  r.episode = episode;
  r.map_rows = 20;
  r.map_cols = 30;
  return r;
}

// B readings whose signal encodes (drone, tick) so that mixed-up samples show.
inline ObservationMsg Observation(int world, int drone, int64_t tick, int envs) {
  ObservationMsg m;
  m.world_id = world;
  m.drone_id = drone;
  m.tick = tick;
  // env.links: drones 0, 1 and 3 heard, never this drone itself.
  const uint32_t heard = 0b1011u & ~(drone < 32 ? 1u << drone : 0u);
  for (int e = 0; e < envs; ++e) {
    m.reading.push_back(Reading(e, 7, float(drone) * 0.1f + float(e % 10) * 0.01f));
    m.reading.back().heard = heard;
  }
  if (envs > 1) {  // env 1 just ended: done, with the first reading of the next episode
    m.reading[1].done = m.reading[1].success = true;
    EnvReset r{1, Reading(1, 8, 0.5f)};
    r.reading.step = 0;
    m.reset.push_back(r);
    // env.floor_plan: the walls of its next episode, 20 x 30 cells in 75
    // octets whose pattern follows the tick.
    EnvPlan p{1, std::vector<uint8_t>(75)};
    for (size_t k = 0; k < p.walls.size(); ++k) p.walls[k] = uint8_t(k * 7 + size_t(tick));
    m.plan.push_back(p);
  }
  return m;
}

inline ActionMsg Action(int world, int drone, int64_t tick, int envs) {
  ActionMsg a;
  a.world_id = world;
  a.drone_id = drone;
  a.tick = tick;
  for (int e = 0; e < envs; ++e) a.actions.push_back(uint8_t((e + tick) % kNumActions));
  return a;
}

inline PolicyWeightsMsg Weights(int64_t version, size_t floats) {
  PolicyWeightsMsg w;
  w.version = version;
  w.round = version;
  w.env_steps = version * 1000;
  w.params.resize(floats);
  for (size_t i = 0; i < floats; ++i) w.params[i] = float(version) + float(i % 997) * 1e-3f;
  return w;
}

inline MapDeltaMsg MapDeltas(int world, int drone, int64_t tick) {
  MapDeltaMsg m;
  m.world_id = world;
  m.drone_id = drone;
  m.tick = tick;
  for (int e : {0, 3}) {
    EnvMapDelta d;
    d.env = e;
    d.delta.drone = drone;
    d.delta.episode = 2;
    d.delta.cell = {5, 6, 7};
    d.delta.visits = {1, 2, uint16_t(3 + e)};
    d.delta.obstacle = {40};
    d.delta.position = 7;
    d.delta.step = 11 + e;
    if (e == 3) d.delta.signal_sum = {0.5f, 1.5f, 2.25f};  // env.share_readings; env 0 without
    // env.links.relay: env 3's last cell and obstacle are another drone's, forwarded.
    if (e == 3) d.delta.relay = {RelaySegment{drone == 0 ? 1 : 0, 1, 1, 6, 10}};
    m.env.push_back(d);
  }
  return m;
}

// Takes until `n` samples arrived in total (appended to *all) or `timeout`.
template <class T>
bool TakeAtLeast(TopicReader<T>* r, size_t n, std::vector<T>* all, Millis timeout = Millis(8000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::vector<T> got;
  while (all->size() < n) {
    const auto left =
        std::chrono::duration_cast<Millis>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0 || !r->WaitAny(left)) break;
    r->Take(&got, 64);
    all->insert(all->end(), got.begin(), got.end());
  }
  return all->size() >= n;
}

// Across vendors a sample written right after both ends report a match was
// once never delivered (BusCrossVendor, a full run under load; the cause is
// not pinned down, and the runtime re-sends what matters). A test of exact,
// in-order delivery must not depend on that moment. So write `probe` every
// 100 ms until the reader has one, then drop what came; the samples written
// after it are what the test checks. A late probe may still follow; callers
// drop samples with the probe's tick.
template <class T>
bool PrimeUntilHeard(TopicWriter<T>* w, TopicReader<T>* r, const T& probe,
                     Millis timeout = Millis(8000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::vector<T> got;
  while (std::chrono::steady_clock::now() < deadline) {
    if (!w->Write(probe)) return false;
    if (r->WaitAny(Millis(100)) && r->Take(&got, 64) > 0) return true;
  }
  return false;
}

// Drops the samples of `tick` (a late probe of PrimeUntilHeard).
template <class T>
void DropTick(std::vector<T>* all, int64_t tick) {
  std::erase_if(*all, [tick](const T& m) { return m.tick == tick; });
}

// Threads of this process now (entries of /proc/self/task).
inline int ThreadCount() {
  int n = 0;
  if (DIR* d = opendir("/proc/self/task")) {
    while (dirent* e = readdir(d))
      if (e->d_name[0] != '.') ++n;
    closedir(d);
  }
  return n;
}

}  // namespace uavloc::bus::testing
