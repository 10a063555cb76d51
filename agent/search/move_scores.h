// The score inputs (env.score_inputs): how a searcher's other moves compare
// with the one it picks. The one-hot belief inputs say only which move the
// searcher makes; a policy that is to improve on it (a student of the
// `rollout` teacher) also needs to see when another move is nearly as good,
// and where the rest of the candidates lie.
#pragma once

#include <algorithm>
#include <span>

#include "agent/search/baselines.h"
#include "agent/search/goal_search.h"

namespace uavloc {

inline constexpr int kScoreObsDim = 2 * kNumActions;

// From one BFS on the drone's replica (first moves as ReplicaBfs::Run gives
// them: of the shortest paths to a cell, the first found), for each move k:
//   out[k]     the best goal score whose path starts with k, over the best of
//              all moves (so 1 in the searcher's sweep direction): while
//              sweeping, gain(i) / (moves + kDistOffset) as SearchGoal scores;
//              else 1 / moves to the nearest candidate;
//   out[8 + k] the share of the reachable candidates whose path starts with k.
// All 0 when nothing is reachable. `gain` is read only while `sweep`.
template <class Gain, class IsCandidate>
void WriteMoveScores(ReplicaBfs& bfs, const MapReplica& map, const SensorReading& r, bool sweep,
                     Gain&& gain, IsCandidate&& is_candidate, std::span<float> out) {
  double best[kNumActions] = {}, share[kNumActions] = {};
  double candidates = 0;
  bfs.Run(map, r, {}, [&](int i, int dist, int a) {
    const bool cand = is_candidate(i);
    if (cand) share[a] += 1, candidates += 1;
    const double score = sweep ? gain(i) / double(dist + kDistOffset) : cand ? 1.0 / dist : 0.0;
    best[a] = std::max(best[a], score);
    return false;
  });
  const double top = *std::max_element(best, best + kNumActions);
  for (int k = 0; k < kNumActions; ++k) {
    out[size_t(k)] = top > 0 ? float(best[k] / top) : 0.f;
    out[size_t(kNumActions + k)] = candidates > 0 ? float(share[k] / candidates) : 0.f;
  }
}

}  // namespace uavloc
