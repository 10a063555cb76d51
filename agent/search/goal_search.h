// Goal choice shared by the `belief` and `bayes` searchers: the sweep's
// gain-per-move goal, the nearest candidate once the target is pinned, the
// most consistent cell as a fallback, and the stall guard between them.
// Tuned for belief on test / test-large with 1 and 2 drones (see
// baseline_belief.cc). Not thread-safe (BoxSums holds its table).
#pragma once

#include <algorithm>
#include <vector>

#include "agent/search/baselines.h"

namespace uavloc {

// Half-width of the box whose candidates a goal "sees": the largest box inside
// the weak disc (4 sqrt 2 < 6), so arriving at a goal clears its whole box.
inline constexpr int kGainRadius = 4;
inline constexpr int kDistOffset = 1;         // sweep score = gain / (moves + offset)
inline constexpr int kSweepClaimRadius = 6;   // peers' goals kept apart while sweeping
inline constexpr int kPinnedClaimRadius = 2;  // ... and once the target is pinned

// Summed-area table of a per-cell weight, for box sums in O(1).
class BoxSums {
 public:
  // weight(index) for every cell of a rows x cols map.
  template <class Weight>
  void Build(int rows, int cols, Weight&& weight);
  // Sum of the weights within Chebyshev distance `radius` of cell `index`.
  double Sum(int index, int radius) const;

 private:
  int rows_ = 0, cols_ = 0;
  std::vector<double> sat_;
};

// One drone's goal: while `sweep`, the reachable cell of largest
// gain(i) / (moves + kDistOffset) (gain <= (2 kGainRadius + 1)^2); else, or
// if none scores, the nearest cell with is_candidate(i); else the reachable
// cell of smallest key(i) >= 0 (candidates unreachable on this replica). Only
// cells with allowed(i) (SwarmPlanner's claims).
template <class Gain, class IsCandidate, class Key, class Allowed>
ReplicaBfs::Result SearchGoal(ReplicaBfs& bfs, const MapReplica& map, const SensorReading& r,
                              bool sweep, Gain&& gain, IsCandidate&& is_candidate, Key&& key,
                              Allowed&& allowed) {
  if (sweep) {
    constexpr double kMaxGain = (2 * kGainRadius + 1) * (2 * kGainRadius + 1);
    auto res = bfs.MaxScore(
        map, r, {},
        [&](int i, int dist) { return allowed(i) ? gain(i) / double(dist + kDistOffset) : 0.0; },
        [&](int dist) { return kMaxGain / double(dist + kDistOffset); });
    if (res.action >= 0) return res;
  }
  auto res = bfs.Nearest(map, r, {}, [&](int i) { return is_candidate(i) && allowed(i); });
  if (res.action >= 0) return res;
  return bfs.MinKey(map, r, {}, [&](int i) { return allowed(i) ? key(i) : -1; });
}

// Runs plan(e, env_ctx, env_actions) for each env of a batch in which some
// drone decides; an env whose episode is over gets action 0 for every drone.
template <class Plan>
void ForEachDecidingEnv(int envs, int drones, std::span<const DroneContext> ctx,
                        std::span<int> actions, Plan&& plan) {
  for (int e = 0; e < envs; ++e) {
    auto env_ctx = ctx.subspan(size_t(e) * drones, drones);
    auto env_actions = actions.subspan(size_t(e) * drones, drones);
    if (std::none_of(env_ctx.begin(), env_ctx.end(), Decides)) {
      std::fill(env_actions.begin(), env_actions.end(), 0);  // episode over
      continue;
    }
    plan(e, env_ctx, env_actions);
  }
}

// Gain-per-move goals can in principle alternate without progress: Stalled()
// turns true once the candidate count has not changed for rows + cols steps.
class StallWatch {
 public:
  void Reset() { candidates_ = -1, steps_ = 0; }
  // Call once per step with the current candidate count.
  void Update(int candidates) {
    if (candidates != candidates_) {
      candidates_ = candidates, steps_ = 0;
    } else {
      ++steps_;
    }
  }
  bool Stalled(int rows, int cols) const { return steps_ > rows + cols; }

 private:
  int candidates_ = -1;  // candidate count when it last changed
  int steps_ = 0;        // steps since then
};

// ------------------------------------------------------------ template bodies

template <class Weight>
void BoxSums::Build(int rows, int cols, Weight&& weight) {
  rows_ = rows, cols_ = cols;
  const int w = cols + 1;
  sat_.assign(size_t(rows + 1) * w, 0.0);
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < cols; ++col) {
      sat_[(row + 1) * w + col + 1] = sat_[row * w + col + 1] + sat_[(row + 1) * w + col] -
                                      sat_[row * w + col] + double(weight(row * cols + col));
    }
  }
}

inline double BoxSums::Sum(int index, int radius) const {
  const int w = cols_ + 1, row = index / cols_, col = index % cols_;
  const int r0 = std::max(0, row - radius), r1 = std::min(rows_, row + radius + 1);
  const int c0 = std::max(0, col - radius), c1 = std::min(cols_, col + radius + 1);
  return sat_[r1 * w + c1] - sat_[r0 * w + c1] - sat_[r1 * w + c0] + sat_[r0 * w + c0];
}

}  // namespace uavloc
