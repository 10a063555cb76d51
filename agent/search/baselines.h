// Non-learned policies behind the Policy interface (agent/search/policy.h), the
// yardsticks of every evaluation table:
//   random    uniform among moves that do not crash into a sensed obstacle;
//   frontier  nearest-frontier exploration (Yamauchi 1997, "A frontier-based
//             approach for autonomous exploration") on the replica, switching
//             to signal hill-climbing once a signal > 0 was sensed;
//   belief    keeps the set of cells where the target can still be given every
//             signal reading so far; until a signal > 0 it sweeps (goal: most
//             candidates per move), then walks to the nearest candidate;
//   bayes     a grid posterior over the target's cell (ideal signal or the
//             radio model, several or moving targets); plans like belief;
//   rollout   one step of lookahead: simulates belief or bayes after each
//             move on targets drawn from the drone's posterior, takes the
//             move of least expected cost (multiagent rollout for swarms);
//   oracle    reads the ground truth and follows a shortest path to the nearest
//             localizing cell (a lower bound on steps; DESIGN §2 "oracle").
// All are batched over envs x drones (row e * drones + d) and keep per-env
// memory, reset when ctx.episode_start. Drones of one env live in one policy
// object, so they share readings and pick distinct goals. No drone moves into a
// sensed obstacle (or squeezes diagonally between two) or into the cell another
// drone occupies when the World resolves its move (ascending drone id), unless
// every move does (a lower-id drone gives way if one changed move frees it;
// with many drones the World's order can still trap a drone whose only exit
// holds a higher-id drone — there is no "stay" action). Rows whose reading is
// done or inactive get action 0.
// Not thread-safe; Act() allocates only when the batch or map size grows.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <span>
#include <vector>

#include "agent/search/policy.h"

namespace uavloc {

// True when `action` crashes given a reading's obstacle flags: the flag is set,
// or the move is diagonal and both orthogonal neighbours are flagged — the
// Grid::MoveCrashes rule evaluated on sensed flags.
bool FlagsCrash(const SensorReading& r, int action);

// Breadth-first search on a drone's replica: known obstacles are walls, unknown
// cells are optimistic (passable), diagonal squeezes between two known
// obstacles are forbidden. The first move is checked against the reading's
// flags (which know the true neighbours) and must not enter a `blocked` cell.
// Buffers are reused across calls (stamped, never cleared).
class ReplicaBfs {
 public:
  struct Result {
    int action = -1;  // first move of a shortest path, -1 when no goal reachable
    int goal = -1;    // cell index of the goal found
    int dist = -1;    // moves to it
  };
  // Nearest cell (not the start) with is_goal(index) true.
  template <class IsGoal>
  Result Nearest(const MapReplica& map, const SensorReading& r, std::span<const Cell> blocked,
                 IsGoal&& is_goal);
  // Over every reachable cell with key(index) >= 0, the one of smallest key,
  // then nearest. Used as a fallback when no preferred goal is reachable.
  template <class Key>
  Result MinKey(const MapReplica& map, const SensorReading& r, std::span<const Cell> blocked,
                Key&& key);
  // Over every reachable cell, the one of largest score(index, dist) > 0
  // (first found on ties); action -1 when no score is positive. The search
  // stops once bound(dist), an upper bound of any score at that distance (non-
  // increasing in dist), cannot beat the best found.
  template <class Score, class Bound>
  Result MaxScore(const MapReplica& map, const SensorReading& r, std::span<const Cell> blocked,
                  Score&& score, Bound&& bound);
  // Expands the BFS in order of distance; visit(index, dist, first_action)
  // returns true to stop.
  template <class Visit>
  void Run(const MapReplica& map, const SensorReading& r, std::span<const Cell> blocked,
           Visit&& visit);

 private:
  std::vector<uint32_t> stamp_;
  std::vector<int32_t> queue_;
  std::vector<int32_t> dist_;
  std::vector<int8_t> first_;
  uint32_t gen_ = 0;
};

// True when the drone of this row flies and decides this step.
inline bool Decides(const DroneContext& c) { return c.reading->active && !c.reading->done; }

// The cells drone d of an env must not enter this step, given the moves of
// drones < d already chosen in `actions`: the next cells of flying lower ids
// and the current cells of flying higher ids (the World resolves ascending).
void BlockedCells(std::span<const DroneContext> env_ctx, std::span<const int> actions, int d,
                  std::vector<Cell>* out);

// A random move that crashes into neither a sensed obstacle nor a `blocked`
// cell (else one avoiding sensed obstacles only, else 0).
int RandomSafeMove(const SensorReading& r, std::span<const Cell> blocked, std::mt19937_64& rng);

// True when move `a` of drone d avoids its sensed obstacles and BlockedCells.
bool MoveSafe(std::span<const DroneContext> env_ctx, std::span<const int> actions, int d, int a);

// For drone d boxed in by peers (no MoveSafe move) after lower ids chose:
// changes the move of one lower-id drone so that d gets a safe move while
// every drone in between keeps one. Returns false (nothing changed) if no
// single change helps — e.g. the World's order itself traps d.
bool FreeBoxedDrone(std::span<const DroneContext> env_ctx, std::span<int> actions, int d);

// The fallback move of drone d: frees it with FreeBoxedDrone if boxed in, then
// RandomSafeMove. `blocked` is scratch (left holding d's blocked cells).
int FallbackMove(std::span<const DroneContext> env_ctx, std::span<int> actions, int d,
                 std::vector<Cell>* blocked, std::mt19937_64& rng);

// Goal assignment and conflict-free first moves for the drones of one env.
// search(d, allowed) returns drone d's BFS result for goals with allowed(index)
// true. Goals are handed out greedily by distance (nearest drone-goal pair
// first); later drones avoid goals within Chebyshev distance `claim_radius` of
// claimed ones unless nothing else is reachable. Then, in ascending drone id,
// each first move avoids BlockedCells (re-planning to the same goal if needed);
// drones without a reachable goal take FallbackMove.
class SwarmPlanner {
 public:
  template <class Search>
  void Plan(std::span<const DroneContext> env_ctx, int claim_radius, Search&& search,
            std::mt19937_64& rng, std::span<int> actions);
  ReplicaBfs& bfs() { return bfs_; }

 private:
  bool NearClaim(int index, int cols, int radius) const;
  ReplicaBfs bfs_;
  std::vector<ReplicaBfs::Result> result_;
  std::vector<Cell> claimed_, blocked_;
  std::vector<uint8_t> assigned_, waived_;
};

// The target distances d a signal reading s allows under DESIGN's ideal model
// (SignalBelief's rule; TargetPosterior uses it too): lo <= d <= hi, hi = +inf
// when s says only "at least lo" (s = 0, or the none section). s > 0 means d =
// weak_radius (1 - s) within a tolerance of 1e-4 or 3 noise_std; quantised,
// the distance range of the sections within that tolerance of s (else the
// nearest section).
struct DistanceBand {
  double lo = 0, hi = 0;
};
DistanceBand SignalDistanceBand(double s, const proto::SignalConfig& sig);

// The belief over target cells from signal readings (the `belief` baseline,
// exposed for tests). Each reading at cell p with strength s constrains the
// target distance d = |p - target|: s = 0 means d >= r_weak, s > 0 means
// d = r_weak (1 - s) (tolerance 1e-4, or 3 noise_std; a section's distance
// range when the signal is quantised). Cells within near_range of a position
// where the swarm did not localize, and sensed obstacles, are ruled out. A
// candidate is a cell consistent with the most readings — with exact readings
// exactly the consistent cells — so the set is never empty.
// Implementation: violations(c) = offset + delta_[c] with an implicit common
// offset; each reading touches only the disc of radius <= r_weak around p (a
// ring reading adds 1 to the offset and subtracts 1 inside its band), and a histogram of delta_
// over cells not ruled out tracks the minimum level — O(r_weak^2) per reading.
class SignalBelief {
 public:
  // New episode on a rows x cols map; `max_readings` bounds the readings added.
  void Reset(int rows, int cols, int max_readings, const proto::EnvConfig& env);
  // Adds one reading (position, signal, obstacle flags).
  void Add(const SensorReading& r);
  bool IsCandidate(int index) const { return !out_[index] && delta_[index] == min_; }
  bool IsCandidate(Cell c) const { return IsCandidate(c.row * cols_ + c.col); }
  int Candidates() const { return hist_[min_ - lo_]; }
  // Violations of a cell not ruled out (-1 when ruled out).
  int Key(int index) const { return out_[index] ? -1 : delta_[index] - min_; }
  // True once a reading bounded the distance from above (s > 0): the target
  // is then near a known ring rather than anywhere unexplored.
  bool HasRing() const { return ring_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }

 private:
  void Bump(int index, int by);
  void RuleOut(int index);
  void AddSignal(Cell p, double s);
  // f(index, distance) for every cell within the box of `radius` around p.
  template <class F>
  void ForDisc(Cell p, double radius, F&& f);
  int rows_ = 0, cols_ = 0;
  proto::SignalConfig signal_;
  double near_ = 1.5;
  bool ring_ = false;
  std::vector<int32_t> delta_;
  std::vector<uint8_t> out_;
  std::vector<int32_t> hist_;  // count of cells not ruled out per delta level
  int lo_ = 0;                 // delta level of hist_[0]
  int min_ = 0;                // smallest level with a non-zero count
  int readings_ = 0, max_readings_ = 0;
};

// The baselines (MakeBaselinePolicy in agent/search/policy.h dispatches by name).
std::unique_ptr<Policy> MakeRandomPolicy(uint64_t seed);
std::unique_ptr<Policy> MakeFrontierPolicy(uint64_t seed);
std::unique_ptr<Policy> MakeBeliefPolicy(const proto::EnvConfig& env, uint64_t seed);
std::unique_ptr<Policy> MakeOraclePolicy(const proto::EnvConfig& env, uint64_t seed);
// `bayes`: a Bayesian searcher on TargetPosterior (agent/search/target_posterior.h),
// planned like `belief` (agent/search/baseline_bayes.cc).
std::unique_ptr<Policy> MakeBayesPolicy(const proto::EnvConfig& env, uint64_t seed);
// `rollout`: one step of lookahead on belief or bayes (env.rollout;
// agent/search/baseline_rollout.cc). Throws std::invalid_argument naming the
// env.rollout field that is out of range.
// With env.rollout.base_policy set, the base is made by the loader below.
std::unique_ptr<Policy> MakeRolloutPolicy(const proto::EnvConfig& env, uint64_t seed);
// Loads env.rollout.base_policy once and returns what makes a fresh learned
// base from it (one per env): a Policy that computes its own observation and
// can be cloned. The searchers know no network, so the learner's library
// registers it (agent/learned/viewing_policy.h: EnableLearnedRolloutBase)
// from main(); until then such a config is refused.
using RolloutBaseMaker = std::function<std::unique_ptr<Policy>()>;
using RolloutBaseLoader = RolloutBaseMaker (*)(const proto::EnvConfig& env);
void SetRolloutBaseLoader(RolloutBaseLoader loader);
// The searcher `rollout` looks ahead on: env.rollout.base, or when empty
// `bayes` under env.radio, several or moving targets and `belief` otherwise.
std::string RolloutBaseName(const proto::EnvConfig& env);

// ------------------------------------------------------------ template bodies

template <class Visit>
void ReplicaBfs::Run(const MapReplica& map, const SensorReading& r, std::span<const Cell> blocked,
                     Visit&& visit) {
  const int rows = map.rows(), cols = map.cols(), n = rows * cols;
  if (int(stamp_.size()) < n) {
    stamp_.assign(n, 0);
    queue_.resize(n);
    dist_.resize(n);
    first_.resize(n);
    gen_ = 0;
  }
  if (++gen_ == 0) {  // wrapped: forget every stamp once in 2^32 searches
    std::fill(stamp_.begin(), stamp_.end(), 0);
    gen_ = 1;
  }
  const Cell s = r.position;
  if (s.row < 0 || s.row >= rows || s.col < 0 || s.col >= cols) return;
  stamp_[s.row * cols + s.col] = gen_;
  int tail = 0;
  // First ring: the reading's flags are the truth about the neighbours.
  for (int a = 0; a < kNumActions; ++a) {
    const Cell c = Moved(s, a);
    if (FlagsCrash(r, a) || c.row < 0 || c.row >= rows || c.col < 0 || c.col >= cols) continue;
    bool taken = false;
    for (Cell b : blocked) taken |= (b == c);
    const int i = c.row * cols + c.col;
    if (taken || stamp_[i] == gen_) continue;
    stamp_[i] = gen_;
    dist_[i] = 1;
    first_[i] = int8_t(a);
    queue_[tail++] = i;
    if (visit(i, 1, a)) return;
  }
  for (int head = 0; head < tail; ++head) {
    const int i = queue_[head];
    const Cell c{i / cols, i % cols};
    for (int a = 0; a < kNumActions; ++a) {
      const Cell nb = Moved(c, a);
      if (nb.row < 0 || nb.row >= rows || nb.col < 0 || nb.col >= cols) continue;
      const int j = nb.row * cols + nb.col;
      if (stamp_[j] == gen_ || map.StateAt(j) == kObstacle) continue;
      if (IsDiagonal(a) && map.State({nb.row, c.col}) == kObstacle &&
          map.State({c.row, nb.col}) == kObstacle) {
        continue;
      }
      stamp_[j] = gen_;
      dist_[j] = dist_[i] + 1;
      first_[j] = first_[i];
      queue_[tail++] = j;
      if (visit(j, dist_[j], first_[j])) return;
    }
  }
}

template <class IsGoal>
ReplicaBfs::Result ReplicaBfs::Nearest(const MapReplica& map, const SensorReading& r,
                                       std::span<const Cell> blocked, IsGoal&& is_goal) {
  Result res;
  Run(map, r, blocked, [&](int i, int d, int a) {
    if (!is_goal(i)) return false;
    res = {a, i, d};
    return true;
  });
  return res;
}

template <class Key>
ReplicaBfs::Result ReplicaBfs::MinKey(const MapReplica& map, const SensorReading& r,
                                      std::span<const Cell> blocked, Key&& key) {
  Result res;
  int best = -1;
  Run(map, r, blocked, [&](int i, int d, int a) {
    const int k = key(i);
    if (k < 0 || (best >= 0 && k >= best)) return false;
    best = k;
    res = {a, i, d};
    return k == 0;  // BFS order: nothing later is both as good and nearer
  });
  return res;
}

template <class Score, class Bound>
ReplicaBfs::Result ReplicaBfs::MaxScore(const MapReplica& map, const SensorReading& r,
                                        std::span<const Cell> blocked, Score&& score,
                                        Bound&& bound) {
  Result res;
  double best = 0;
  Run(map, r, blocked, [&](int i, int d, int a) {
    if (best > 0 && bound(d) <= best) return true;
    const double v = score(i, d);
    if (v > best) best = v, res = {a, i, d};
    return false;
  });
  return res;
}

template <class Search>
void SwarmPlanner::Plan(std::span<const DroneContext> env_ctx, int claim_radius, Search&& search,
                        std::mt19937_64& rng, std::span<int> actions) {
  const int n = int(env_ctx.size());
  result_.assign(n, {});
  assigned_.assign(n, 0);
  waived_.assign(n, 0);
  claimed_.clear();
  auto all = [](int) { return true; };
  for (int d = 0; d < n; ++d) {
    if (Decides(env_ctx[d])) {
      result_[d] = search(d, all);
    } else {
      assigned_[d] = 1;
    }
  }
  // Greedy assignment: the nearest pending drone-goal pair claims its goal.
  for (;;) {
    int pick = -1;
    for (int d = 0; d < n; ++d) {
      if (assigned_[d] || result_[d].action < 0) continue;
      if (pick < 0 || result_[d].dist < result_[pick].dist) pick = d;
    }
    if (pick < 0) break;
    assigned_[pick] = 1;
    const int cols = env_ctx[pick].replica->cols();
    claimed_.push_back({result_[pick].goal / cols, result_[pick].goal % cols});
    for (int d = 0; d < n; ++d) {
      if (assigned_[d] || waived_[d] || result_[d].action < 0) continue;
      if (!NearClaim(result_[d].goal, cols, claim_radius)) continue;
      auto r = search(d, [&](int i) { return !NearClaim(i, cols, claim_radius); });
      if (r.action >= 0) {
        result_[d] = r;
      } else {
        waived_[d] = 1;  // nothing unclaimed reachable: share a goal
      }
    }
  }
  // Conflict-free first moves in ascending drone id.
  for (int d = 0; d < n; ++d) {
    const DroneContext& c = env_ctx[d];
    if (!Decides(c)) {
      actions[d] = 0;
      continue;
    }
    BlockedCells(env_ctx, actions, d, &blocked_);
    int a = result_[d].action;
    bool ok = a >= 0;
    for (Cell b : blocked_) ok = ok && !(b == Moved(c.reading->position, a));
    if (!ok && a >= 0) {
      const int goal = result_[d].goal;
      a = bfs_.Nearest(*c.replica, *c.reading, blocked_, [&](int i) { return i == goal; }).action;
      ok = a >= 0;
    }
    actions[d] = ok ? a : FallbackMove(env_ctx, actions, d, &blocked_, rng);
  }
}

}  // namespace uavloc
