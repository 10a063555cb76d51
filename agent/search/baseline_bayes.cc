// `bayes`: search with a grid posterior. TargetPosterior (agent/
// target_posterior.h) holds where a not-yet-found target can be given every
// reading of the env's drones (own and peers'), the replicas' walls and, with
// a moving target, its random walk. Planning is belief's (SearchGoal and
// SwarmPlanner, agent/search/baselines.h) with the posterior in place of the set:
//   * sweep, until a reading has put the target on a band: the reachable cell
//     maximising posterior-mass-in-its-box / (moves + 1), the mass measured
//     relative to the most probable cell;
//   * pinned, once concentrated: the nearest of the most probable cells
//     (posterior level 0), else the reachable cell of lowest level.
// On DESIGN's ideal signal the level-0 cells are exactly SignalBelief's
// candidates and the sweep weight is their indicator, so `bayes` then decides
// as `belief` does, apart from the cells it also rules out by line of sight.
// With several targets readings are one-sided (no band), so it sweeps.
// Work per step: a posterior update per reading (TargetPosterior's cost), a
// summed-area table of the weights (sweep only) and early-stopping BFS.
#include "agent/search/baselines.h"
#include "agent/search/goal_search.h"
#include "agent/search/target_posterior.h"

namespace uavloc {
namespace {

class BayesPolicy final : public Policy {
 public:
  BayesPolicy(const proto::EnvConfig& env, uint64_t seed) : env_(env), rng_(seed) {}
  std::string name() const override { return "bayes"; }
  std::unique_ptr<Policy> Clone() const override { return std::make_unique<BayesPolicy>(*this); }

  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    if (int(posterior_.size()) < envs) posterior_.resize(envs);
    if (int(stall_.size()) < envs) stall_.resize(envs);
    ForEachDecidingEnv(envs, drones, ctx, actions, [&](int e, auto env_ctx, auto env_actions) {
      TargetPosterior& post = posterior_[e];
      const SensorReading& first = *env_ctx[0].reading;
      if (env_ctx[0].episode_start) stall_[e].Reset();
      ObserveEnvStep(env_ctx, env_, &post);
      stall_[e].Update(post.TopCount());
      const bool sweep = !post.HasRing() && !stall_[e].Stalled(first.map_rows, first.map_cols);
      if (sweep) {
        // Ideal model, fixed target: the candidate indicator, exactly belief's
        // gain; else the mass relative to the most probable cell.
        const bool indicator = post.CountsViolations();
        gain_.Build(post.rows(), post.cols(), [&](int i) {
          return indicator ? double(post.IsTop(i)) : post.P(i) / post.MaxP();
        });
      }
      auto search = [&](int d, auto&& allowed) {
        return SearchGoal(
            planner_.bfs(), *env_ctx[d].replica, *env_ctx[d].reading, sweep,
            [&](int i) { return gain_.Sum(i, kGainRadius); }, [&](int i) { return post.IsTop(i); },
            [&](int i) { return post.Level(i); }, allowed);
      };
      planner_.Plan(env_ctx, sweep ? kSweepClaimRadius : kPinnedClaimRadius, search, rng_,
                    env_actions);
    });
  }

 private:
  proto::EnvConfig env_;
  std::mt19937_64 rng_;
  SwarmPlanner planner_;
  std::vector<TargetPosterior> posterior_;
  BoxSums gain_;  // posterior weight per box (sweep only)
  std::vector<StallWatch> stall_;
};

}  // namespace

std::unique_ptr<Policy> MakeBayesPolicy(const proto::EnvConfig& env, uint64_t seed) {
  return std::make_unique<BayesPolicy>(env, seed);
}

}  // namespace uavloc
