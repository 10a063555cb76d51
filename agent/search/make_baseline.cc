// MakeBaselinePolicy and the movement helpers every baseline shares: the crash
// rule on sensed flags, the World's drone-order conflicts and the safe random
// fallback (agent/search/baselines.h).
#include <array>
#include <cstdlib>

#include "agent/search/baselines.h"

namespace uavloc {

bool FlagsCrash(const SensorReading& r, int action) {
  if (r.obstacle[action]) return true;
  if (!IsDiagonal(action)) return false;
  // The orthogonal neighbours of a diagonal move are the adjacent directions.
  return r.obstacle[(action + kNumActions - 1) % kNumActions] &&
         r.obstacle[(action + 1) % kNumActions];
}

void BlockedCells(std::span<const DroneContext> env_ctx, std::span<const int> actions, int d,
                  std::vector<Cell>* out) {
  out->clear();
  for (int e = 0; e < int(env_ctx.size()); ++e) {
    if (e == d || !Decides(env_ctx[e])) continue;
    const Cell p = env_ctx[e].reading->position;
    out->push_back(e < d ? Moved(p, actions[e]) : p);
  }
}

int RandomSafeMove(const SensorReading& r, std::span<const Cell> blocked, std::mt19937_64& rng) {
  std::array<int, kNumActions> safe{};
  for (int pass = 0; pass < 2; ++pass) {
    int n = 0;
    for (int a = 0; a < kNumActions; ++a) {
      if (FlagsCrash(r, a)) continue;
      bool taken = false;
      if (pass == 0) {
        for (Cell b : blocked) taken |= (b == Moved(r.position, a));
      }
      if (!taken) safe[n++] = a;
    }
    if (n > 0) return safe[std::uniform_int_distribution<int>(0, n - 1)(rng)];
  }
  return 0;  // boxed in on all sides: every move crashes
}

bool MoveSafe(std::span<const DroneContext> env_ctx, std::span<const int> actions, int d, int a) {
  const SensorReading& r = *env_ctx[d].reading;
  if (a < 0 || a >= kNumActions || FlagsCrash(r, a)) return false;
  const Cell to = Moved(r.position, a);
  for (int e = 0; e < int(env_ctx.size()); ++e) {
    if (e == d || !Decides(env_ctx[e])) continue;
    const Cell p = env_ctx[e].reading->position;
    if (to == (e < d ? Moved(p, actions[e]) : p)) return false;
  }
  return true;
}

bool FreeBoxedDrone(std::span<const DroneContext> env_ctx, std::span<int> actions, int d) {
  auto has_safe = [&](int k) {
    for (int a = 0; a < kNumActions; ++a) {
      if (MoveSafe(env_ctx, actions, k, a)) return true;
    }
    return false;
  };
  for (int e = d - 1; e >= 0; --e) {
    if (!Decides(env_ctx[e])) continue;
    const int old = actions[e];
    for (int a = 0; a < kNumActions; ++a) {
      actions[e] = a;
      if (a == old || !MoveSafe(env_ctx, actions, e, a)) continue;
      bool ok = true;
      for (int k = e + 1; k < d && ok; ++k) {
        ok = !Decides(env_ctx[k]) || MoveSafe(env_ctx, actions, k, actions[k]);
      }
      if (ok && has_safe(d)) return true;
    }
    actions[e] = old;
  }
  return false;
}

int FallbackMove(std::span<const DroneContext> env_ctx, std::span<int> actions, int d,
                 std::vector<Cell>* blocked, std::mt19937_64& rng) {
  bool boxed = true;
  for (int a = 0; a < kNumActions && boxed; ++a) boxed = !MoveSafe(env_ctx, actions, d, a);
  if (boxed && FreeBoxedDrone(env_ctx, actions, d)) BlockedCells(env_ctx, actions, d, blocked);
  return RandomSafeMove(*env_ctx[d].reading, *blocked, rng);
}

bool SwarmPlanner::NearClaim(int index, int cols, int radius) const {
  const int row = index / cols, col = index % cols;
  for (Cell g : claimed_) {
    if (std::abs(g.row - row) <= radius && std::abs(g.col - col) <= radius) return true;
  }
  return false;
}

std::unique_ptr<Policy> MakeBaselinePolicy(const std::string& name, const proto::EnvConfig& env,
                                           uint64_t seed) {
  if (name == "random") return MakeRandomPolicy(seed);
  if (name == "frontier") return MakeFrontierPolicy(seed);
  if (name == "belief") return MakeBeliefPolicy(env, seed);
  if (name == "oracle") return MakeOraclePolicy(env, seed);
  if (name == "bayes") return MakeBayesPolicy(env, seed);
  if (name == "rollout") return MakeRolloutPolicy(env, seed);
  return nullptr;
}

}  // namespace uavloc
