// `frontier`: nearest-frontier exploration (B. Yamauchi, "A frontier-based
// approach for autonomous exploration", CIRA 1997) on the drone's replica. A
// frontier is an unknown cell next to a visited one; each drone walks a BFS
// shortest path (known-free and unknown cells, never a known obstacle) to the
// nearest frontier not claimed by a peer. Once any drone of the env senses a
// signal > 0 the env switches to hill-climbing: it keeps the best-signal cell
// and visits its unvisited neighbours, moving on when a better cell is found;
// when they are exhausted (a wall between it and the target) exploration
// resumes. All drones of an env share the best cell and claim distinct goals.
#include <cstdlib>

#include "agent/search/baselines.h"

namespace uavloc {
namespace {

// Chebyshev radius around claimed exploration goals (spreads the swarm out).
constexpr int kExploreClaimRadius = 3;

class FrontierPolicy final : public Policy {
 public:
  explicit FrontierPolicy(uint64_t seed) : rng_(seed) {}
  std::string name() const override { return "frontier"; }

  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    if (int(best_.size()) < envs) best_.resize(envs);
    for (int e = 0; e < envs; ++e) {
      auto env_ctx = ctx.subspan(size_t(e) * drones, drones);
      auto env_actions = actions.subspan(size_t(e) * drones, drones);
      Best& best = best_[e];
      if (env_ctx[0].episode_start) best = Best{};
      for (const DroneContext& c : env_ctx) {
        if (Decides(c) && c.reading->signal > best.signal) {
          best.signal = c.reading->signal;
          best.cell = c.reading->position;
        }
      }
      const bool hill = best.signal > 0;
      auto search = [&](int d, auto&& allowed) {
        const MapReplica& map = *env_ctx[d].replica;
        const SensorReading& r = *env_ctx[d].reading;
        const int cols = map.cols();
        ReplicaBfs& bfs = planner_.bfs();
        if (hill) {
          auto res = bfs.Nearest(map, r, {}, [&](int i) {
            const int dr = std::abs(i / cols - best.cell.row),
                      dc = std::abs(i % cols - best.cell.col);
            return std::max(dr, dc) == 1 && map.StateAt(i) == kUnknown && allowed(i);
          });
          if (res.action >= 0) return res;
        }
        return bfs.Nearest(map, r, {}, [&](int i) {
          return map.StateAt(i) == kUnknown && NextToVisited(map, i) && allowed(i);
        });
      };
      planner_.Plan(env_ctx, hill ? 0 : kExploreClaimRadius, search, rng_, env_actions);
    }
  }

 private:
  struct Best {
    float signal = 0;
    Cell cell;
  };
  static bool NextToVisited(const MapReplica& map, int i) {
    const Cell c{i / map.cols(), i % map.cols()};
    for (int a = 0; a < kNumActions; ++a) {
      if (map.State(Moved(c, a)) >= kVisited1) return true;
    }
    return false;
  }
  std::mt19937_64 rng_;
  SwarmPlanner planner_;
  std::vector<Best> best_;
};

}  // namespace

std::unique_ptr<Policy> MakeFrontierPolicy(uint64_t seed) {
  return std::make_unique<FrontierPolicy>(seed);
}

}  // namespace uavloc
