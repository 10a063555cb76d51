// Invalid-action masking (Huang & Ontanon 2022, "A Closer Look at Invalid Action
// Masking in Policy Gradient Algorithms"): the policy never picks a move that
// its OWN obstacle sensor shows would crash. It reads nothing but the first 8
// observation inputs (obstacle flags in action order, DESIGN §2), so execution
// stays decentralized. Other drones are not obstacles here: with
// env.mask_drone_cells a shield after the policy keeps a drone out of their
// cells (agent/mask/drone_mask.h, which uses BlockedMoves below).
//
// A masked logit is set to kMaskedLogit rather than -inf: exp() of it is exactly
// 0 in float and double, and p * log p stays 0 * finite = 0, so softmax, entropy
// and their gradients need no special case (the gradient reaching a masked logit
// is p = 0). When the flags block all 8 moves (impossible on a connected map)
// nothing is masked, so the distribution is always well defined.
#pragma once

#include <array>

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

}  // namespace uavloc::nn
