// `random`: every flying drone picks uniformly among the moves that crash into
// neither a sensed obstacle nor a peer (agent/search/baselines.h). Memoryless; the
// only state is the seeded generator, so a run is reproducible.
#include "agent/search/baselines.h"

namespace uavloc {
namespace {

class RandomPolicy final : public Policy {
 public:
  explicit RandomPolicy(uint64_t seed) : rng_(seed) {}
  std::string name() const override { return "random"; }

  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    for (int e = 0; e < envs; ++e) {
      auto env_ctx = ctx.subspan(size_t(e) * drones, drones);
      auto env_actions = actions.subspan(size_t(e) * drones, drones);
      for (int d = 0; d < drones; ++d) {
        if (!Decides(env_ctx[d])) {
          env_actions[d] = 0;
          continue;
        }
        BlockedCells(env_ctx, env_actions, d, &blocked_);
        env_actions[d] = FallbackMove(env_ctx, env_actions, d, &blocked_, rng_);
      }
    }
  }

 private:
  std::mt19937_64 rng_;
  std::vector<Cell> blocked_;
};

}  // namespace

std::unique_ptr<Policy> MakeRandomPolicy(uint64_t seed) {
  return std::make_unique<RandomPolicy>(seed);
}

}  // namespace uavloc
