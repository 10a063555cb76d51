// The ground-truth simulator of one environment (contract in world.h; rules in
// DESIGN §2, after the authors' simulator leonfdo/Single_Multi_drone).
#include "world/world.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "common/sensing/signal.h"

namespace uavloc {

World::World(const proto::EnvConfig& env) : env_(env), radio_(env.radio()), links_(env) {}

void World::Reset(const Scenario& scenario, int drones, int64_t episode) {
  // Checked on every reset, so the message is built only on failure.
  auto fail = [&scenario](const std::string& what) {
    throw std::invalid_argument("World::Reset(" + scenario.name + "): " + what);
  };
  if (drones < 1 || size_t(drones) > scenario.starts.size()) {
    fail(std::to_string(drones) + " drones but the scenario has " +
         std::to_string(scenario.starts.size()) + " starts; expected 1 <= drones <= starts");
  }
  const Grid& g = scenario.grid;
  if (g.size() <= 0 || !g.InBounds(scenario.target)) {
    fail("target is outside the map (or the map is empty)");
  }
  for (int d = 0; d < drones; ++d) {
    const Cell s = scenario.starts[size_t(d)];
    if (g.IsObstacle(s)) {
      fail("start " + std::to_string(d) + " is off the map or on an obstacle");
    }
    for (int e = 0; e < d; ++e) {
      if (scenario.starts[size_t(e)] == s) {
        fail("starts " + std::to_string(e) + " and " + std::to_string(d) + " share a cell");
      }
    }
  }
  const int k = std::max(1, env_.targets());
  if (size_t(k - 1) > scenario.extra_targets.size()) {
    fail("env.targets is " + std::to_string(k) + " but the scenario has " +
         std::to_string(1 + scenario.extra_targets.size()) +
         " target(s); expected a suite with at least as many (test-multi has 3)");
  }
  scenario_ = &scenario;
  // Also seeds the random walk, so it is a function of (scenario, episode);
  // neither is needed (nor paid for on every reset) with DESIGN's fixed target.
  const bool moving = env_.target_speed() > 0.f;
  if (env_.radio().enabled() || moving) shadow_seed_ = ShadowSeed(scenario);
  if (links_.enabled()) link_seed_ = LinkModel::Seed(scenario);
  heard_.assign(size_t(drones), 0u);
  targets_.assign(1, scenario.target);
  targets_.insert(targets_.end(), scenario.extra_targets.begin(),
                  scenario.extra_targets.begin() + (k - 1));
  found_step_.assign(size_t(k), -1);
  found_count_ = 0;
  moves_.reserve(kNumActions);
  if (moving) target_rng_.seed(shadow_seed_ ^ (uint64_t(episode) * 0x9E3779B97F4A7C15ULL));
  drones_ = drones;
  step_ = 0;
  crashes_ = 0;
  kinds_ = CrashKinds{};
  episode_ = episode;
  done_ = false;
  success_ = false;
  pos_.assign(scenario.starts.begin(), scenario.starts.begin() + drones);
  active_.assign(size_t(drones), 1);
  readings_.assign(size_t(drones), SensorReading{});
  // The start needs no success check: episodes are decided by moves, and
  // generated starts lie outside the weak radius anyway (DESIGN §2).
  Sense();
}

void World::Step(std::span<const int> actions) {
  if (done_ || scenario_ == nullptr) return;  // contract: call Reset after done
  const Grid& g = scenario_->grid;
  for (SensorReading& r : readings_) {
    r.crashed = r.localized = r.success = r.truncated = r.done = false;
  }
  if (env_.target_speed() > 0.f) MoveTargets();
  before_.assign(pos_.begin(), pos_.end());  // capacity kept: no allocation after the first
  for (int d = 0; d < drones_; ++d) {
    if (!active_[size_t(d)]) continue;
    const int a = size_t(d) < actions.size() ? actions[size_t(d)] : -1;
    bool crash = a < 0 || a >= kNumActions || g.MoveCrashes(pos_[size_t(d)], a);
    kinds_.obstacle += crash;
    const Cell to = crash ? pos_[size_t(d)] : Moved(pos_[size_t(d)], a);
    // Drones with a lower id have already moved; higher ids are where they were.
    for (int e = 0; e < drones_ && !crash; ++e) {
      crash = e != d && active_[size_t(e)] && pos_[size_t(e)] == to;
      if (crash && e > d) ++kinds_.held;
      if (crash && e < d) {
        ++kinds_.entered;
        const Cell from = before_[size_t(e)], me = before_[size_t(d)];
        kinds_.entered_unseen += Chebyshev(from, me) > 1;
      }
    }
    if (crash) {
      active_[size_t(d)] = 0;
      readings_[size_t(d)].crashed = true;
      ++crashes_;
    } else {
      pos_[size_t(d)] = to;
    }
  }
  ++step_;
  // Found first, so this step's readings are already of the targets left.
  DetectTargets();
  Sense();

  const bool any_active = std::any_of(active_.begin(), active_.end(), [](uint8_t a) { return a; });
  const bool truncated = !success_ && any_active && step_ >= env_.max_steps();
  done_ = success_ || !any_active || truncated;
  for (SensorReading& r : readings_) {
    r.success = success_;
    r.truncated = truncated;
    r.done = done_;
  }
}

void World::MoveTargets() {
  const Grid& g = scenario_->grid;
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  for (size_t t = 0; t < targets_.size(); ++t) {
    if (found_step_[t] >= 0 || unit(target_rng_) >= env_.target_speed()) continue;
    moves_.clear();  // capacity kNumActions, reserved by Reset: no allocation
    for (int a = 0; a < kNumActions; ++a)
      if (!g.MoveCrashes(targets_[t], a)) moves_.push_back(a);
    if (moves_.empty()) continue;
    std::uniform_int_distribution<int> pick(0, int(moves_.size()) - 1);
    targets_[t] = Moved(targets_[t], moves_[size_t(pick(target_rng_))]);
  }
}

void World::DetectTargets() {
  const Grid& g = scenario_->grid;
  const proto::DetectionConfig& det = env_.detection();
  for (size_t t = 0; t < targets_.size(); ++t) {
    if (found_step_[t] >= 0) continue;
    for (int d = 0; d < drones_; ++d) {
      if (!active_[size_t(d)] || !Localizes(g, pos_[size_t(d)], targets_[t], det)) continue;
      readings_[size_t(d)].localized = true;  // every drone that has it this step
      found_step_[t] = step_;
    }
    found_count_ += found_step_[t] >= 0;
  }
  success_ = found_count_ == int(targets_.size());
}

float World::SignalAt(Cell p, std::mt19937_64* rng) const {
  // The strongest emitter not yet found (all of them once every one is).
  const Grid& g = scenario_->grid;
  const bool all_found = found_count_ == int(targets_.size());
  if (env_.radio().enabled()) {
    double rssi = -1e30;
    for (size_t t = 0; t < targets_.size(); ++t) {
      if (!all_found && found_step_[t] >= 0) continue;
      // Each target its own shadowing field; target 0 keeps the one-target seed.
      const uint64_t seed = shadow_seed_ + uint64_t(t) * 0xA24BAED4963EE407ULL;
      rssi = std::max(rssi, radio_.ReportedRssi(g, p, targets_[t], seed, rng));
    }
    return radio_.Normalise(rssi);
  }
  const proto::SignalConfig& sig = env_.signal();
  double dist = 1e30;
  for (size_t t = 0; t < targets_.size(); ++t)
    if (all_found || found_step_[t] < 0) dist = std::min(dist, Distance(p, targets_[t]));
  return sig.quantize() ? QuantizedStrength(SignalSection(dist, sig)) : SignalStrength(dist, sig);
}

bool SensingDrawsFromRng(const proto::EnvConfig& env) {
  return env.radio().enabled() || env.signal().noise_std() > 0.f;
}

float World::MeanSignalAt(Cell at) const {
  return scenario_ == nullptr ? 0.f : SignalAt(at, nullptr);
}

void World::Sense() {
  const Grid& g = scenario_->grid;
  // env.links: the receivers' masks of this step's MapDeltas (0 when off).
  if (links_.enabled()) links_.Decide(g, pos_, active_, link_seed_, episode_, step_, heard_);
  const proto::SignalConfig& sig = env_.signal();
  const float radius = env_.reward().proximity_radius();
  const float radius2 = radius * radius;
  const float noise_std = sig.noise_std();
  for (int d = 0; d < drones_; ++d) {
    SensorReading& r = readings_[size_t(d)];
    const Cell p = pos_[size_t(d)];
    r.position = p;
    r.active = active_[size_t(d)] != 0;
    r.step = step_;
    r.episode = episode_;
    r.map_rows = g.rows();
    r.map_cols = g.cols();
    r.heard = heard_[size_t(d)];
    for (int a = 0; a < kNumActions; ++a) r.obstacle[size_t(a)] = g.IsObstacle(Moved(p, a));

    float s = SignalAt(p, r.active ? rng_ : nullptr);
    if (!env_.radio().enabled() && noise_std > 0.f && rng_ != nullptr && r.active) {
      std::normal_distribution<float> noise(0.f, noise_std);  // no allocation
      s = std::clamp(s + noise(*rng_), 0.f, 1.f);
    }
    r.signal = s;

    r.neighbour.fill(0);
    r.drone.fill(0);
    for (int e = 0; e < drones_; ++e) {
      if (e == d || !active_[size_t(e)]) continue;
      const int dx = pos_[size_t(e)].col - p.col;
      const int dy = pos_[size_t(e)].row - p.row;
      // The obstacle sensor sees an adjacent drone; the direction in action order.
      if (std::abs(dx) <= 1 && std::abs(dy) <= 1) {
        for (int a = 0; a < kNumActions; ++a) {
          if (kMoveRow[a] == dy && kMoveCol[a] == dx) r.drone[size_t(a)] = 1;
        }
      }
      if (float(dx * dx + dy * dy) > radius2) continue;
      // Quadrants as the authors' code (y grows south); each other drone sets one flag.
      if (dx >= 0 && dy < 0) {
        r.neighbour[0] = 1;  // NE
      } else if (dx < 0 && dy <= 0) {
        r.neighbour[1] = 1;  // NW
      } else if (dx <= 0 && dy > 0) {
        r.neighbour[2] = 1;  // SW
      } else if (dx > 0 && dy >= 0) {
        r.neighbour[3] = 1;  // SE
      }
    }
  }
}

}  // namespace uavloc
