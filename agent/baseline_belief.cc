// `belief`: Bayesian-flavoured search with a set-valued belief. SignalBelief
// (agent/baselines.h) keeps the cells where the target can still be given all
// readings of the env's drones; each drone walks a BFS shortest path on its
// replica (unknown cells optimistic) to the nearest candidate not claimed by a
// peer, re-planning every step. With s = 0 everywhere this sweeps the map with
// a range-6 "sensor"; the first s > 0 pins the target to a ring, and a second
// reading to a few cells. Work per step: O(r_weak^2) belief update plus a BFS
// that stops at the nearest candidate.
#include <cmath>
#include <limits>

#include "agent/baselines.h"

namespace uavloc {

void SignalBelief::Reset(int rows, int cols, int max_readings, const proto::EnvConfig& env) {
  rows_ = rows;
  cols_ = cols;
  weak_ = env.signal().weak_radius();
  strong_ = env.signal().strong_radius();
  moderate_ = env.signal().moderate_radius();
  near_ = env.detection().near_range();
  quantize_ = env.signal().quantize();
  tol_ = std::max(1e-4, 3.0 * env.signal().noise_std());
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
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kEps = 1e-6;
  double lo = 0, hi = kInf;
  if (quantize_) {
    // Sections by level q: 0 none, 1 weak, 2 moderate, 3 strong (level q / 3).
    const double inner[4] = {weak_, moderate_, strong_, 0};   // exclusive lower bound
    const double outer[4] = {kInf, weak_, moderate_, strong_};  // inclusive upper bound
    int qa = 4, qb = -1, nearest = 0;
    for (int q = 0; q < 4; ++q) {
      if (std::abs(q / 3.0 - s) <= std::max(tol_, 1e-3)) qa = std::min(qa, q), qb = q;
      if (std::abs(q / 3.0 - s) < std::abs(nearest / 3.0 - s)) nearest = q;
    }
    if (qb < 0) qa = qb = nearest;
    lo = qb == 3 ? 0 : inner[qb] + kEps;
    hi = outer[qa] + kEps;
  } else {
    const double s_lo = s - tol_, s_hi = std::min(1.0, s + tol_);
    lo = std::max(0.0, weak_ * (1 - s_hi)) - kEps;
    hi = s_lo > 0 ? weak_ * (1 - s_lo) + kEps : kInf;
  }
  if (hi < kInf) {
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

constexpr int kBeliefClaimRadius = 2;

class BeliefPolicy final : public Policy {
 public:
  BeliefPolicy(const proto::EnvConfig& env, uint64_t seed) : env_(env), rng_(seed) {}
  std::string name() const override { return "belief"; }

  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    if (int(belief_.size()) < envs) belief_.resize(envs);
    for (int e = 0; e < envs; ++e) {
      auto env_ctx = ctx.subspan(size_t(e) * drones, drones);
      auto env_actions = actions.subspan(size_t(e) * drones, drones);
      SignalBelief& belief = belief_[e];
      const SensorReading& first = *env_ctx[0].reading;
      if (env_ctx[0].episode_start) {
        belief.Reset(first.map_rows, first.map_cols, (env_.max_steps() + 1) * drones, env_);
      }
      for (const DroneContext& c : env_ctx) {
        if (Decides(c)) belief.Add(*c.reading);
      }
      auto search = [&](int d, auto&& allowed) {
        const MapReplica& map = *env_ctx[d].replica;
        const SensorReading& r = *env_ctx[d].reading;
        ReplicaBfs& bfs = planner_.bfs();
        auto res = bfs.Nearest(map, r, {}, [&](int i) { return belief.IsCandidate(i) && allowed(i); });
        if (res.action >= 0) return res;
        // Candidates unreachable on this replica (noisy readings): the most
        // consistent reachable cell instead.
        return bfs.MinKey(map, r, {}, [&](int i) { return allowed(i) ? belief.Key(i) : -1; });
      };
      planner_.Plan(env_ctx, kBeliefClaimRadius, search, rng_, env_actions);
    }
  }

 private:
  proto::EnvConfig env_;
  std::mt19937_64 rng_;
  SwarmPlanner planner_;
  std::vector<SignalBelief> belief_;
};

}  // namespace

std::unique_ptr<Policy> MakeBeliefPolicy(const proto::EnvConfig& env, uint64_t seed) {
  return std::make_unique<BeliefPolicy>(env, seed);
}

}  // namespace uavloc
