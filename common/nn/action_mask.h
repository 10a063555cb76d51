// Invalid-action masking (Huang & Ontanon 2022, "A Closer Look at Invalid Action
// Masking in Policy Gradient Algorithms"): the policy never picks a move that
// its OWN obstacle sensor shows would crash. It reads nothing but the first 8
// observation inputs (obstacle flags in action order, DESIGN §2), so execution
// stays decentralized. The neighbour inputs only give quadrants; with
// env.mask_drone_cells a drone also avoids the adjacent cells its obstacle
// sensor shows another drone in (ShieldSensedDrones below). That cannot be
// known for the cell another drone enters in the same step, so such collisions
// stay a learnt behaviour.
//
// A masked logit is set to kMaskedLogit rather than -inf: exp() of it is exactly
// 0 in float and double, and p * log p stays 0 * finite = 0, so softmax, entropy
// and their gradients need no special case (the gradient reaching a masked logit
// is p = 0). When the flags block all 8 moves (impossible on a connected map)
// nothing is masked, so the distribution is always well defined.
#pragma once

#include <array>
#include <cstdint>

#include "common/nn/types.h"

namespace uavloc::nn {

inline constexpr double kMaskedLogit = -1e9;

// blocked[k] for one observation row: obstacle flag k, or a diagonal move whose
// two orthogonal neighbours are both obstacles (the world's crash rule).
template <typename Flag>
std::array<bool, 8> BlockedMoves(const Flag& flag) {
  std::array<bool, 8> blocked{};
  for (int k = 0; k < 8; ++k) {
    blocked[k] = flag(k) > 0.5;
    if (k % 2 == 1) blocked[k] = blocked[k] || (flag(k - 1) > 0.5 && flag((k + 1) % 8) > 0.5);
  }
  return blocked;
}

// logits: rows x 8, obs: rows x obs_dim (obs_dim >= 8), same rows.
template <typename S>
void MaskBlockedActions(const ConstRef<S>& obs, MatX<S>* logits) {
  for (Eigen::Index i = 0; i < logits->rows(); ++i) {
    const auto blocked = BlockedMoves([&](int k) { return double(obs(i, k)); });
    bool any_open = false;
    for (bool b : blocked) any_open = any_open || !b;
    if (!any_open) continue;
    for (int k = 0; k < 8; ++k)
      if (blocked[k]) (*logits)(i, k) = S(kMaskedLogit);
  }
}

// The move a drone makes with env.mask_drone_cells: `picked` (the policy's
// argmax or sample) unless it enters a cell `drone` flags (another drone holds
// it now); then the highest-logit move that neither a drone nor the obstacle
// flags (`obs`, BlockedMoves) block, first index on ties. A shield after the
// policy (Alshiekh et al. 2018, "Safe Reinforcement Learning via Shielding")
// rather than a mask inside it: the rollout keeps the policy's own pick and
// log-probability, so the PPO loss needs no extra input, and for an argmax
// policy the result equals masking those logits. The mask is conservative: a
// lower-id drone that moves away first would have freed its cell (the World
// resolves in ascending id), but a drone does not know the other's id or move.
// When every move is blocked, `picked` stands.
inline int ShieldSensedDrones(const float* logits, const float* obs, const uint8_t* drone,
                              int picked) {
  if (!drone[picked]) return picked;
  const auto blocked = BlockedMoves([&](int k) { return double(obs[k]); });
  int best = -1;
  for (int k = 0; k < 8; ++k) {
    if (drone[k] || blocked[k]) continue;
    if (best < 0 || logits[k] > logits[best]) best = k;
  }
  return best < 0 ? picked : best;
}

}  // namespace uavloc::nn
