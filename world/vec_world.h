// B independent environments of N drones stepped together (DESIGN §1), env i
// seeded seed + i, auto-reset. Step() does not allocate on steps where no
// episode ends; an ending episode costs its summary (the layout string, free
// within the small-string buffer) and whatever ScenarioSource::Next does.
// Call ResetAll() once before the first Step(). Not thread-safe, except StepEnv
// on distinct envs.
// After Step(): Final(e, d) is the reading that ends the step (done / rewards);
// if the episode ended, env e has already been reset and Current(e, d) is the
// first reading of the new episode (otherwise Current == Final).
#pragma once

#include <memory>
#include <random>
#include <span>
#include <array>
#include <vector>

#include "common/config.h"
#include "world/scenario_source.h"
#include "world/world.h"

namespace uavloc {

struct EpisodeSummary {
  int env = 0;
  int64_t episode = 0;
  bool success = false;
  int steps = 0;
  int crashes = 0;
  std::string layout;
  // env.targets: how many, and the step each was found at (-1: not found).
  int targets = 1;
  std::array<int, kMaxTargets> found_step{};
};

class VecWorld {
 public:
  // Throws std::invalid_argument for envs < 1, drones < 1 or no source.
  VecWorld(const proto::EnvConfig& env, int envs, int drones, uint64_t seed,
           std::unique_ptr<ScenarioSource> source);
  void ResetAll();
  // actions[e * drones + d]; a missing or invalid action crashes that drone.
  void Step(std::span<const int> actions);
  // Step() in two halves, for a caller that works on envs in parallel (in-
  // process training): StepEnv(e) for every env — distinct envs may step
  // concurrently, each World has its own rng — then ResetDone() on one thread,
  // which resets the finished envs in ascending order (they share the
  // scenario source). Same results as Step(). Between the two, Final(e, d) is
  // set and world(e).done() tells whether env e's episode ended.
  void StepEnv(int e, std::span<const int> actions);
  void ResetDone();
  // Draws the next scenario of every env that has none drawn yet, for its
  // next reset — for a caller with time to spare between steps (the DDS
  // world while its agents compute). The draws come from each env's rng in
  // the order its resets would make them, so results equal those without
  // it; where sensing draws from the same rng (SensingDrawsFromRng) that
  // order would change, and this does nothing. False when it did nothing.
  bool PrefetchResets();

  int envs() const { return int(worlds_.size()); }
  int drones() const { return drones_; }
  const SensorReading& Final(int e, int d) const { return final_[e * drones_ + d]; }
  const SensorReading& Current(int e, int d) const { return worlds_[e].readings()[d]; }
  const World& world(int e) const { return worlds_[e]; }
  // Episodes finished by the last Step() (ascending env), cleared by ResetAll().
  const std::vector<EpisodeSummary>& finished() const { return finished_; }

 private:
  void ResetEnv(int e);
  int drones_;
  std::unique_ptr<ScenarioSource> source_;
  std::vector<World> worlds_;
  std::vector<std::mt19937_64> rngs_;
  std::vector<int64_t> episode_;
  bool can_prefetch_;
  std::vector<const Scenario*> prefetched_;  // per env; null = none drawn
  std::vector<SensorReading> final_;
  std::vector<EpisodeSummary> finished_;
};

}  // namespace uavloc
