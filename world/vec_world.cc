// B environments stepped together with auto-reset (contract in vec_world.h).
#include "world/vec_world.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

namespace uavloc {

VecWorld::VecWorld(const proto::EnvConfig& env, int envs, int drones, uint64_t seed,
                   std::unique_ptr<ScenarioSource> source)
    : drones_(drones), source_(std::move(source)), can_prefetch_(!SensingDrawsFromRng(env)) {
  if (envs < 1 || drones < 1) {
    throw std::invalid_argument("VecWorld: envs " + std::to_string(envs) + ", drones " +
                                std::to_string(drones) + "; expected both >= 1");
  }
  if (!source_) throw std::invalid_argument("VecWorld: no scenario source");
  // Seeds are seed + env id (envpool's convention, STYLE.md). The rngs are
  // created before the worlds point at them and never reallocate.
  rngs_.reserve(size_t(envs));
  for (int e = 0; e < envs; ++e) rngs_.emplace_back(seed + uint64_t(e));
  worlds_.reserve(size_t(envs));
  for (int e = 0; e < envs; ++e) {
    worlds_.emplace_back(env);
    worlds_.back().SetRng(&rngs_[size_t(e)]);
  }
  episode_.assign(size_t(envs), 0);
  prefetched_.assign(size_t(envs), nullptr);
  final_.assign(size_t(envs) * size_t(drones), SensorReading{});
  finished_.reserve(size_t(envs));
}

void VecWorld::ResetEnv(int e) {
  const Scenario* s = std::exchange(prefetched_[size_t(e)], nullptr);
  if (s == nullptr) s = &source_->Next(e, drones_, rngs_[size_t(e)]);
  worlds_[size_t(e)].Reset(*s, drones_, episode_[size_t(e)]++);
}

bool VecWorld::PrefetchResets() {
  if (!can_prefetch_) return false;
  for (int e = 0; e < envs(); ++e)
    if (prefetched_[size_t(e)] == nullptr)
      prefetched_[size_t(e)] = &source_->Next(e, drones_, rngs_[size_t(e)]);
  return true;
}

void VecWorld::ResetAll() {
  finished_.clear();
  for (int e = 0; e < envs(); ++e) {
    ResetEnv(e);
    const std::vector<SensorReading>& r = worlds_[size_t(e)].readings();
    std::copy(r.begin(), r.end(), final_.begin() + ptrdiff_t(e) * drones_);
  }
}

void VecWorld::Step(std::span<const int> actions) {
  for (int e = 0; e < envs(); ++e) StepEnv(e, actions);
  ResetDone();
}

void VecWorld::StepEnv(int e, std::span<const int> actions) {
  World& w = worlds_[size_t(e)];
  const size_t first = size_t(e) * size_t(drones_);
  // A short action span makes the missing drones crash (World's rule for
  // invalid actions) rather than read out of bounds.
  const std::span<const int> mine =
      first < actions.size()
          ? actions.subspan(first, std::min(actions.size() - first, size_t(drones_)))
          : std::span<const int>();
  w.Step(mine);
  const std::vector<SensorReading>& r = w.readings();
  std::copy(r.begin(), r.end(), final_.begin() + ptrdiff_t(first));
}

void VecWorld::ResetDone() {
  finished_.clear();
  for (int e = 0; e < envs(); ++e) {
    const World& w = worlds_[size_t(e)];
    if (!w.done()) continue;
    EpisodeSummary& s = finished_.emplace_back();  // capacity envs: no reallocation
    s.env = e;
    s.episode = w.readings().front().episode;
    s.success = w.success();
    s.steps = w.step();
    s.crashes = w.crashes();
    s.targets = w.targets();
    s.found_step.fill(-1);
    std::copy(w.found_step().begin(), w.found_step().end(), s.found_step.begin());
    s.layout = w.scenario().layout;  // allocates only past the small-string buffer
    ResetEnv(e);
  }
}

}  // namespace uavloc
