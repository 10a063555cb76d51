// Categorical action distribution over logits (one row per sample): log-softmax,
// entropy, and the backward pass of a loss that depends on log pi(a|s) and on
// the entropy H(pi(.|s)) of every row.
#pragma once

#include "common/nn/types.h"

namespace uavloc::nn {

// logp = logits - logsumexp(logits) row by row (max-shifted, so stable).
// `row_scratch` is resized to N once.
template <typename S>
void LogSoftmax(const ConstRef<S>& logits, MatX<S>* logp, VecX<S>* row_scratch);

// entropy(i) = -sum_k p_ik logp_ik with p = exp(logp).
template <typename S>
void Entropy(const ConstRef<S>& logp, VecX<S>* entropy);

// dL/dlogits for L = sum_i g_logp(i) * logp(i, a_i) + g_entropy(i) * entropy(i):
//   dlogits(i,k) = g_logp(i) * ([k == a_i] - p_ik) - g_entropy(i) * p_ik (logp_ik + H_i).
// Rows with g_logp(i) == 0 never read actions(i), so padding may hold any value;
// the other actions must lie in [0, logits.cols()).
template <typename S>
void CategoricalBackward(const ConstRef<S>& logp, const Eigen::Ref<const Eigen::VectorXi>& actions,
                         const ConstVecRef<S>& entropy, const ConstVecRef<S>& g_logp,
                         const ConstVecRef<S>& g_entropy, MatX<S>* dlogits);

}  // namespace uavloc::nn
