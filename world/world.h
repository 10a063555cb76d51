// Ground truth for one environment of N drones (DESIGN §2): applies actions,
// resolves crashes in ascending drone id, measures signal, detects success and
// produces each drone's SensorReading. Knows nothing about learned maps.
// Beyond DESIGN (env.targets, env.target_speed): K targets, each found once an
// active drone Localizes it (its reading says localized; success once all are
// found), readings from the strongest target not yet found, and targets that
// random-walk before the drones move, seeded by the scenario and episode.
// Step() does not allocate. Not thread-safe.
#pragma once

#include <random>
#include <span>
#include <vector>

#include "common/report/crash_kinds.h"
#include "common/grid.h"
#include "common/proto/config.pb.h"
#include "common/sensing/links.h"
#include "common/sensing/radio.h"
#include "common/sensing/sensor.h"

namespace uavloc {

// Whether World's steps and resets draw from the env's rng (signal noise,
// the radio's per-reading noise). When they do not, only the scenario source
// draws from it, so scenarios can be drawn ahead of their reset without
// changing any result (VecWorld::PrefetchResets).
bool SensingDrawsFromRng(const proto::EnvConfig& env);

class World {
 public:
  explicit World(const proto::EnvConfig& env);

  // Starts an episode on `scenario` with its first `drones` starts (throws
  // std::invalid_argument if it has fewer, or a start is off the map, on an
  // obstacle or shared). `scenario` must outlive the episode. Fills readings()
  // (step 0; no success check at the start).
  void Reset(const Scenario& scenario, int drones, int64_t episode);
  // Throws std::invalid_argument also when the scenario holds fewer than
  // env.targets targets (target + extra_targets).
  //
  // One swarm step; actions[d] in [0, 8) for active drones (ignored for
  // inactive ones). Invalid or missing action values count as a crash. Moves
  // are applied in ascending drone id: moving into an obstacle, off the map,
  // diagonally between two obstacles, or into the cell an active drone holds
  // at that moment crashes (the drone stays where it was and is out for the
  // episode). Then each target not yet found is found if an active drone
  // Localizes it (those drones' readings say localized), every drone is
  // sensed, and success once every target is found; done on success, when no
  // drone flies, or truncated at env.max_steps. Targets move (env.target_speed)
  // before the drones. Does nothing once done() (call Reset). Fills readings().
  void Step(std::span<const int> actions);

  const std::vector<SensorReading>& readings() const { return readings_; }
  const Scenario& scenario() const { return *scenario_; }
  int drones() const { return drones_; }
  int step() const { return step_; }
  bool done() const { return done_; }
  bool success() const { return success_; }
  const std::vector<Cell>& positions() const { return pos_; }
  const std::vector<uint8_t>& active() const { return active_; }
  int crashes() const { return crashes_; }
  // Targets of this episode (env.targets), where they are now (they move with
  // env.target_speed), whether each is found and the step it was found at
  // (-1 while not).
  int targets() const { return int(targets_.size()); }
  const std::vector<Cell>& target_cells() const { return targets_; }
  int targets_found() const { return found_count_; }
  const std::vector<int>& found_step() const { return found_step_; }
  // The strength a drone at `at` would read now without per-reading noise:
  // of the strongest target not yet found, env.radio's mean (walls, fixed
  // shadowing) or DESIGN's signal. For pictures (uavloc render --field).
  float MeanSignalAt(Cell at) const;
  // The same crashes by kind (this episode; docs/swarm-scaling.md).
  const CrashKinds& crash_kinds() const { return kinds_; }
  // Of those, moves into the cell of another drone.
  int drone_crashes() const { return int(kinds_.drone()); }
  // Optional noise source for SignalConfig.noise_std and RadioConfig.noise_std_db
  // (seeded by the owner).
  void SetRng(std::mt19937_64* rng) { rng_ = rng; }

 private:
  void Sense();
  void MoveTargets();
  // The strength at `at` (noise from `rng` when non-null, radio only).
  float SignalAt(Cell at, std::mt19937_64* rng) const;
  void DetectTargets();
  proto::EnvConfig env_;
  const Scenario* scenario_ = nullptr;
  int drones_ = 0, step_ = 0, crashes_ = 0;
  CrashKinds kinds_;
  int64_t episode_ = 0;
  bool done_ = false, success_ = false;
  std::vector<Cell> pos_;
  std::vector<Cell> before_;  // positions at the start of Step (crash kinds)
  std::vector<uint8_t> active_;
  std::vector<SensorReading> readings_;
  std::mt19937_64* rng_ = nullptr;
  RadioModel radio_;          // env.radio (used when enabled)
  uint64_t shadow_seed_ = 0;  // ShadowSeed of the scenario
  LinkModel links_;           // env.links (used when enabled)
  uint64_t link_seed_ = 0;    // LinkModel::Seed of the scenario
  std::vector<uint32_t> heard_;  // [receiver]: SensorReading::heard of this step
  std::vector<Cell> targets_;         // current cells, target then extra_targets
  std::vector<int> found_step_;       // -1 = not found yet
  int found_count_ = 0;
  std::mt19937_64 target_rng_;        // the random walk (scenario, episode)
  std::vector<int> moves_;            // scratch: a target's possible moves
};

}  // namespace uavloc
