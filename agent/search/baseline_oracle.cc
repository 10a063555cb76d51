// `oracle`: reads the ground truth (ctx.privileged) and follows a shortest path
// to the nearest cell that localizes the target (DESIGN §2 "oracle"); with
// several or moving targets, to the nearest unfound one where it is now
// (ctx.privileged_targets; greedy, so no longer a lower bound on steps). At each
// episode start it runs one multi-source BFS from all localizing cells on the
// true grid — moves are symmetric (a diagonal squeeze depends on the same two
// orthogonal cells both ways), so the result is every cell's distance to the
// goal set. Each step a drone takes the crash-free, conflict-free move that
// lowers that distance most; alone, its step count equals OracleSteps.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "agent/search/baselines.h"
#include "common/sensing/signal.h"

namespace uavloc {
namespace {

class OraclePolicy final : public Policy {
 public:
  OraclePolicy(const proto::EnvConfig& env, uint64_t seed) : env_(env), rng_(seed) {}
  std::string name() const override { return "oracle"; }

  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    if (int(dist_.size()) < envs) dist_.resize(envs);
    for (int e = 0; e < envs; ++e) {
      auto env_ctx = ctx.subspan(size_t(e) * drones, drones);
      auto env_actions = actions.subspan(size_t(e) * drones, drones);
      if (env_ctx[0].privileged == nullptr) {
        throw std::invalid_argument("oracle policy: no ground truth (DroneContext.privileged)");
      }
      // Targets found or moved change the goal set: the distances follow.
      const Scenario& truth_s = *env_ctx[0].privileged;
      std::span<const Cell> goals = env_ctx[0].privileged_targets;
      if (goals.empty()) goals = std::span<const Cell>(&truth_s.target, 1);
      if (int(goals_.size()) < envs) goals_.resize(envs);
      if (env_ctx[0].episode_start || !std::equal(goals.begin(), goals.end(), goals_[e].begin(),
                                                   goals_[e].end())) {
        goals_[e].assign(goals.begin(), goals.end());
        Distances(truth_s.grid, goals, &dist_[e]);
      }
      const Scenario* truth = env_ctx[0].privileged;
      for (int d = 0; d < drones; ++d) {
        const SensorReading& r = *env_ctx[d].reading;
        if (!Decides(env_ctx[d])) {
          env_actions[d] = 0;
          continue;
        }
        BlockedCells(env_ctx, env_actions, d, &blocked_);
        env_actions[d] = truth ? BestMove(truth->grid, dist_[e], r.position) : -1;
        if (env_actions[d] < 0)
          env_actions[d] = FallbackMove(env_ctx, env_actions, d, &blocked_, rng_);
      }
    }
  }

 private:
  // Crash-free, unblocked move to the neighbour nearest the goal set; -1 if none.
  int BestMove(const Grid& g, const std::vector<int32_t>& dist, Cell p) const {
    int best = -1, best_dist = std::numeric_limits<int32_t>::max();
    for (int a = 0; a < kNumActions; ++a) {
      if (g.MoveCrashes(p, a)) continue;
      const Cell c = Moved(p, a);
      bool taken = false;
      for (Cell b : blocked_) taken |= (b == c);
      const int32_t dc = dist[g.Index(c)];
      if (!taken && dc >= 0 && dc < best_dist) best = a, best_dist = dc;
    }
    return best;
  }

  // Moves from every cell to the nearest cell localizing one of `targets`
  // (-1: unreachable). Several targets: the nearest first, greedily.
  void Distances(const Grid& g, std::span<const Cell> targets, std::vector<int32_t>* dist) {
    dist->assign(g.size(), -1);
    queue_.clear();
    const int k =
        int(std::ceil(std::max(env_.detection().near_range(), env_.detection().los_range())));
    for (Cell t : targets) {
      for (int row = t.row - k; row <= t.row + k; ++row) {
        for (int col = t.col - k; col <= t.col + k; ++col) {
          const Cell c{row, col};
          if (g.IsFree(c) && (*dist)[g.Index(c)] < 0 && Localizes(g, c, t, env_.detection())) {
            (*dist)[g.Index(c)] = 0;
            queue_.push_back(g.Index(c));
          }
        }
      }
    }
    for (size_t head = 0; head < queue_.size(); ++head) {
      const Cell c = g.CellAt(queue_[head]);
      for (int a = 0; a < kNumActions; ++a) {
        if (g.MoveCrashes(c, a)) continue;
        const int j = g.Index(Moved(c, a));
        if ((*dist)[j] >= 0) continue;
        (*dist)[j] = (*dist)[queue_[head]] + 1;
        queue_.push_back(j);
      }
    }
  }

  proto::EnvConfig env_;
  std::mt19937_64 rng_;
  std::vector<std::vector<int32_t>> dist_;
  std::vector<std::vector<Cell>> goals_;  // the target cells dist_ was made for
  std::vector<int32_t> queue_;
  std::vector<Cell> blocked_;
};

}  // namespace

std::unique_ptr<Policy> MakeOraclePolicy(const proto::EnvConfig& env, uint64_t seed) {
  return std::make_unique<OraclePolicy>(env, seed);
}

}  // namespace uavloc
