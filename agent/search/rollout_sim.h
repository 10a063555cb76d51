// The simulations behind the `rollout` searcher (agent/search/baseline_rollout.cc):
// placements of the unfound targets drawn from a drone's posterior, and what
// the base searcher, copied with its memory (Policy::Clone), needs after a
// given first joint move in a World built from the deciding drone's replica
// (known walls; unknown cells free — the base plans them as passable anyway,
// so readings there change nothing it decides and the replica is not copied).
// The cost is steps plus crash_penalty per crash, and at the horizon
// cost_to_go_scale x the BFS moves from the nearest drone to a cell that
// localizes the farthest unfound target. While the swarm sweeps on DESIGN's
// signal the base flies the same path whatever the target until it hears it,
// so one simulation where nothing is heard gives every candidate cell's cost
// at once (SweepCost): the exact expectation over the posterior. With
// env.rollout.unknown_wall_rate the sweep is flown in wall_samples buildings
// with walls drawn where the replicas know nothing, the base learning the
// walls it senses in a copy of the replica.
// One object per worker thread; not thread-safe.
#pragma once

#include <optional>
#include <random>
#include <span>
#include <vector>

#include "agent/search/policy.h"
#include "agent/search/target_posterior.h"
#include "common/map/shortest_path.h"
#include "world/world.h"

namespace uavloc {

class RolloutSim {
 public:
  // One env decision: the base searcher (cloned by every simulation, never
  // changed), the posterior, the cells of the simulated drones (the env's
  // deciding drones in id order), the steps left before env.max_steps, the
  // targets not found yet and whether to use SweepCost. Draws the placements
  // and the noise seed from `rng`.
  // `building_seed` seeds the drawn walls (env.rollout.unknown_wall_rate);
  // none: a draw from `rng`, new at every decision.
  void Begin(const proto::EnvConfig& env, const Policy& base, const TargetPosterior& post,
             std::span<const Cell> drones, int left, int targets, bool sweep,
             std::mt19937_64& rng, std::optional<uint64_t> building_seed);
  // The building of the drone deciding next (its replica, unknown = free),
  // with every placement's distance field for the cost-to-go.
  // `truth` (env.rollout.diagnostic_true_walls): the true building instead.
  void SetBuilding(const MapReplica& replica, const Grid* truth = nullptr);
  // Per placement, the cost of the base after `first` (a move per simulated drone).
  void Costs(std::span<const int> first, std::vector<double>* cost);
  int placements() const { return int(placements_.size()); }
  double weight(int k) const { return weight_[size_t(k)]; }
  // True when the placements are every candidate (weighted) or SweepCost's
  // single exact expectation: the mean cost then has no sampling error.
  bool exact() const { return exact_; }

 private:
  void DrawPlacements(int targets, std::mt19937_64& rng);
  // unknown_wall_rate: one building per sample with walls where the
  // replica knows nothing (seeded by the decision, the same for every move).
  void DrawWalls();
  // wall_prior "lines": each sensed wall whose end points into unknown space
  // goes on, cell by cell, with probability line_continue.
  void ExtendWallLines(const std::vector<uint8_t>& known, std::mt19937_64& rng,
                       Grid* drawn) const;
  double Simulate(int sample, std::span<const int> first);
  double SweepCost(int sample, std::span<const int> first);
  // Steps the base clone until the world is done or stop() says so, calling
  // after_step() after each step.
  template <class Stop, class AfterStep>
  void Fly(std::span<const int> first, Stop&& stop, AfterStep&& after_step);

  const proto::EnvConfig* env_ = nullptr;
  const Policy* base_ = nullptr;
  const TargetPosterior* post_ = nullptr;
  const MapReplica* replica_ = nullptr;
  bool sweep_ = false, exact_ = false, walls_ = false, true_walls_ = false;
  int drones_ = 0;
  uint64_t noise_seed_ = 0;
  uint64_t building_seed_ = 0;
  std::optional<World> world_;
  Scenario scenario_;                // its grid: the building flown in now
  Grid free_grid_;                   // the replica's walls only (unknown = free)
  std::vector<Grid> wall_grids_;     // unknown_wall_rate: per sample, with drawn walls
  MapReplica sim_replica_;           // what the simulated base learns of them
  std::vector<std::vector<Cell>> placements_;  // per placement: the unfound targets
  std::vector<double> weight_;                 // its probability (they sum to 1)
  std::vector<std::vector<int>> dist_;         // placement x target: moves to localize it
  std::vector<double> cumulative_;             // posterior mass up to each cell
  std::vector<int> localizing_, sim_actions_;
  std::vector<Cell> sources_;
  std::vector<DroneContext> sim_ctx_;
  BfsScratch bfs_;
  std::mt19937_64 noise_;
  std::vector<int32_t> heard_;  // SweepCost: per cell the step it is first heard, -1 not yet
  std::vector<float> extra_;    // and the moves then still needed to localize it
};

}  // namespace uavloc
