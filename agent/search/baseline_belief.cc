// `belief`: search with a set-valued belief. SignalBelief (agent/search/baselines.h)
// keeps the cells where the target can still be given all readings of the
// env's drones. Each drone walks a BFS shortest path on its replica (unknown
// cells optimistic), re-planning every step, to a goal not claimed by a peer:
//   * sweep, while every reading is s = 0: the reachable cell maximising
//     candidates-within-its-box / (moves + 1) — each reading clears a disc of
//     r_weak, so this is greedy coverage by information per move (nearest-
//     candidate goals instead left islands behind and cost ~40% more steps on
//     `test`; see the tuning note below);
//   * pinned, after the first s > 0 has put the target on a ring: the nearest
//     candidate; a second reading leaves a few cells.
// Work per step: O(r_weak^2) belief update, a summed-area table of the
// candidates (sweep only) and BFS searches that stop early (nearest goal, or
// once no farther cell can score better).
#include <cmath>
#include <limits>

#include "agent/search/baselines.h"
#include "agent/search/goal_search.h"
#include "agent/search/move_scores.h"

namespace uavloc {

DistanceBand SignalDistanceBand(double s, const proto::SignalConfig& sig) {
  const double weak = sig.weak_radius(), strong = sig.strong_radius();
  const double moderate = sig.moderate_radius();
  const double tol = std::max(1e-4, 3.0 * sig.noise_std());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kEps = 1e-6;
  double lo = 0, hi = kInf;
  if (sig.quantize()) {
    // Sections by level q: 0 none, 1 weak, 2 moderate, 3 strong (level q / 3).
    const double inner[4] = {weak, moderate, strong, 0};     // exclusive lower bound
    const double outer[4] = {kInf, weak, moderate, strong};  // inclusive upper bound
    int qa = 4, qb = -1, nearest = 0;
    for (int q = 0; q < 4; ++q) {
      if (std::abs(q / 3.0 - s) <= std::max(tol, 1e-3)) qa = std::min(qa, q), qb = q;
      if (std::abs(q / 3.0 - s) < std::abs(nearest / 3.0 - s)) nearest = q;
    }
    if (qb < 0) qa = qb = nearest;
    lo = qb == 3 ? 0 : inner[qb] + kEps;
    hi = outer[qa] + kEps;
  } else {
    const double s_lo = s - tol, s_hi = std::min(1.0, s + tol);
    lo = std::max(0.0, weak * (1 - s_hi)) - kEps;
    hi = s_lo > 0 ? weak * (1 - s_lo) + kEps : kInf;
  }
  return {lo, hi};
}

void SignalBelief::Reset(int rows, int cols, int max_readings, const proto::EnvConfig& env) {
  rows_ = rows;
  cols_ = cols;
  signal_ = env.signal();
  near_ = env.detection().near_range();
  const int n = rows * cols;
  delta_.assign(n, 0);
  out_.assign(n, 0);
  // Each reading moves a cell's level by at most one: levels in [-max, max].
  max_readings_ = std::max(0, max_readings);
  lo_ = -max_readings_;
  hist_.assign(2 * size_t(max_readings_) + 1, 0);
  hist_[-lo_] = n;
  min_ = 0;
  readings_ = 0;
  ring_ = false;
}

void SignalBelief::Bump(int index, int by) {
  if (out_[index]) return;
  --hist_[delta_[index] - lo_];
  delta_[index] += by;
  ++hist_[delta_[index] - lo_];
  if (delta_[index] < min_) min_ = delta_[index];
}

void SignalBelief::RuleOut(int index) {
  if (out_[index]) return;
  out_[index] = 1;
  --hist_[delta_[index] - lo_];
}

template <class F>
void SignalBelief::ForDisc(Cell p, double radius, F&& f) {
  const int k = int(std::ceil(radius));
  for (int row = std::max(0, p.row - k); row <= std::min(rows_ - 1, p.row + k); ++row) {
    for (int col = std::max(0, p.col - k); col <= std::min(cols_ - 1, p.col + k); ++col) {
      f(row * cols_ + col, std::hypot(double(row - p.row), double(col - p.col)));
    }
  }
}

void SignalBelief::Add(const SensorReading& r) {
  const Cell p = r.position;
  if (p.row < 0 || p.row >= rows_ || p.col < 0 || p.col >= cols_) return;
  for (int a = 0; a < kNumActions; ++a) {
    const Cell c = Moved(p, a);
    if (r.obstacle[a] && c.row >= 0 && c.row < rows_ && c.col >= 0 && c.col < cols_) {
      RuleOut(c.row * cols_ + c.col);
    }
  }
  // Detection is exact: a target this close would have ended the episode.
  if (!r.success) {
    ForDisc(p, near_, [&](int i, double d) {
      if (d <= near_ + 1e-9) RuleOut(i);
    });
  }
  if (readings_ < max_readings_) {
    ++readings_;
    AddSignal(p, r.signal);
  }
  const int top = lo_ + int(hist_.size()) - 1;
  while (min_ < top && hist_[min_ - lo_] == 0) ++min_;
}

void SignalBelief::AddSignal(Cell p, double s) {
  // The distance interval [lo, hi] (hi = inf: "at least lo") this reading allows.
  const DistanceBand band = SignalDistanceBand(s, signal_);
  const double lo = band.lo, hi = band.hi;
  if (hi < std::numeric_limits<double>::infinity()) {
    ring_ = true;
    // Every cell outside the band violates it: +1 to all (the implicit offset)
    // and -1 inside the band, so only the disc is touched.
    ForDisc(p, hi, [&](int i, double d) {
      if (d >= lo && d <= hi) Bump(i, -1);
    });
  } else if (lo > 0) {
    ForDisc(p, lo, [&](int i, double d) {
      if (d < lo) Bump(i, +1);
    });
  }
}

namespace {

// Goal constants (kGainRadius, kDistOffset, claim radii) live in goal_search.h,
// shared with `bayes`. Tuning on test / test-large with 1 and 2 drones: box
// half-width 4 and offset 1 beat 5 and 6 (at 6 the box corners outside the
// disc never clear and drones dither) and offsets 3 and 6; keeping a goal
// until reached was worse than re-scoring every step.
class BeliefPolicy final : public Policy {
 public:
  BeliefPolicy(const proto::EnvConfig& env, uint64_t seed) : env_(env), rng_(seed) {}
  std::string name() const override { return "belief"; }
  std::unique_ptr<Policy> Clone() const override { return std::make_unique<BeliefPolicy>(*this); }

  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    if (int(belief_.size()) < envs) belief_.resize(envs);
    if (int(stall_.size()) < envs) stall_.resize(envs);
    ForEachDecidingEnv(envs, drones, ctx, actions, [&](int e, auto env_ctx, auto env_actions) {
      SignalBelief& belief = belief_[e];
      const SensorReading& first = *env_ctx[0].reading;
      if (env_ctx[0].episode_start) {
        // Room for every drone's readings of the swarm, also when this
        // searcher decides for one drone and hears the others' (peer_readings).
        const int swarm = std::max(drones, env_ctx[0].replica->drones());
        belief.Reset(first.map_rows, first.map_cols, (env_.max_steps() + 1) * swarm, env_);
        stall_[e].Reset();
      }
      for (const DroneContext& c : env_ctx) {
        if (!Decides(c)) continue;
        for (const SensorReading& p : c.peer_readings) belief.Add(p);
        if (!c.plan_only) belief.Add(*c.reading);
      }
      // After a long stall the env falls back to nearest-candidate goals,
      // whose BFS distance shrinks every step, until the belief shrinks again.
      stall_[e].Update(belief.Candidates());
      const bool sweep = !belief.HasRing() && !stall_[e].Stalled(first.map_rows, first.map_cols);
      if (sweep) {
        gain_.Build(belief.rows(), belief.cols(), [&](int i) { return belief.IsCandidate(i); });
      }
      auto search = [&](int d, auto&& allowed) {
        return SearchGoal(
            planner_.bfs(), *env_ctx[d].replica, *env_ctx[d].reading, sweep,
            [&](int i) { return gain_.Sum(i, kGainRadius); },
            [&](int i) { return belief.IsCandidate(i); }, [&](int i) { return belief.Key(i); },
            allowed);
      };
      planner_.Plan(env_ctx, sweep ? kSweepClaimRadius : kPinnedClaimRadius, search, rng_,
                    env_actions);
      swept_ = sweep;
    });
  }

  bool MoveScores(const DroneContext& c, std::span<float> out) override {
    if (belief_.empty() || out.size() < size_t(kScoreObsDim)) return false;
    const SignalBelief& belief = belief_[0];
    WriteMoveScores(
        planner_.bfs(), *c.replica, *c.reading, swept_,
        [&](int i) { return gain_.Sum(i, kGainRadius); },
        [&](int i) { return belief.IsCandidate(i); }, out);
    return true;
  }

 private:
  proto::EnvConfig env_;
  std::mt19937_64 rng_;
  SwarmPlanner planner_;
  std::vector<SignalBelief> belief_;
  BoxSums gain_;  // candidates per box (sweep only)
  bool swept_ = false;  // the last decision swept (gain_ is its table)
  std::vector<StallWatch> stall_;
};

}  // namespace

std::unique_ptr<Policy> MakeBeliefPolicy(const proto::EnvConfig& env, uint64_t seed) {
  return std::make_unique<BeliefPolicy>(env, seed);
}

}  // namespace uavloc
