// Test helpers for the drone-cell masks (tests/drone_mask_test.cc,
// tests/crash_kinds_test.cc): small plans, one env run the way both runtimes
// run it, and the moves a drone's shield allows.
#pragma once

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "agent/learned/delta_exchange.h"
#include "agent/mask/drone_mask.h"
#include "agent/view/drone_view.h"
#include "common/map/map_io.h"
#include "world/world.h"

namespace uavloc::testing {

constexpr int kN = 0, kNE = 1, kE = 2, kSE = 3, kS = 4, kSW = 5, kW = 6, kNW = 7;

inline bool Possible(uint8_t risk) { return risk > 0 && risk < kCertainCrash; }

inline Scenario Plan(std::vector<std::string> rows, std::vector<Cell> starts) {
  Scenario s;
  s.name = s.layout = "plan";
  s.grid = ParseLayoutRows(rows, "plan");
  s.target = {0, 0};
  s.starts = std::move(starts);
  return s;
}

// One env run the way both runtimes run it (DroneView order: OnStep, the
// peers' deltas, then the decision), each drone moving by its own logits
// through the shield of `mask`.
struct Swarm {
  Swarm(Scenario s, int n, DroneMask mask)
      : scenario(std::move(s)), world(proto::EnvConfig{}), exchange(proto::EnvConfig{}, n), mask(mask) {
    world.Reset(scenario, n, 0);
    views.assign(size_t(n), DroneView(proto::EnvConfig{}, InputGroups{.neighbour = true}));
    for (int d = 0; d < n; ++d) views[size_t(d)].OnReset(world.readings()[size_t(d)], n, d);
    exchange.Exchange(0, views, rng);
  }
  MoveRisk Risk(int d) const {
    return MoveRisks(world.readings()[size_t(d)], views[size_t(d)].replica(), mask);
  }
  // Each drone's policy prefers moves in the order of `prefs[d]`.
  void Step(const std::vector<std::vector<int>>& prefs) {
    std::vector<int> actions;
    for (size_t d = 0; d < prefs.size(); ++d) {
      float logits[kNumActions] = {};
      for (size_t i = 0; i < prefs[d].size(); ++i) logits[prefs[d][i]] = float(10 - i);
      actions.push_back(ShieldMove(logits, Risk(int(d)), prefs[d][0]));
    }
    world.Step(actions);
    for (size_t d = 0; d < views.size(); ++d) views[d].OnStep(world.readings()[d]);
    exchange.Exchange(world.step(), views, rng);
  }
  Scenario scenario;  // the World keeps a pointer to it
  World world;
  std::vector<DroneView> views;
  DeltaExchange exchange;
  std::mt19937_64 rng{1};
  DroneMask mask;
};

// The moves a drone with these risks can make, whatever its policy prefers:
// ShieldMove of every first and second choice.
inline std::vector<int> ShieldedMoves(const MoveRisk& risk) {
  std::vector<int> moves;
  for (int a = 0; a < kNumActions; ++a) {
    for (int b = 0; b < kNumActions; ++b) {
      float logits[kNumActions] = {};
      logits[b] = 1;
      logits[a] = 2;
      const int m = ShieldMove(logits, risk, a);
      if (std::find(moves.begin(), moves.end(), m) == moves.end()) moves.push_back(m);
    }
  }
  return moves;
}

}  // namespace uavloc::testing
