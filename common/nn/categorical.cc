#include "common/nn/categorical.h"

namespace uavloc::nn {

template <typename S>
void LogSoftmax(const ConstRef<S>& logits, MatX<S>* logp, VecX<S>* row_scratch) {
  EnsureShape(logp, logits.rows(), logits.cols());
  EnsureShape(row_scratch, logits.rows(), 1);
  *row_scratch = logits.rowwise().maxCoeff();
  logp->noalias() = logits.colwise() - *row_scratch;
  row_scratch->array() = logp->array().exp().rowwise().sum().log();
  logp->colwise() -= *row_scratch;
}

template <typename S>
void Entropy(const ConstRef<S>& logp, VecX<S>* entropy) {
  EnsureShape(entropy, logp.rows(), 1);
  *entropy = -(logp.array().exp() * logp.array()).rowwise().sum().matrix();
}

template <typename S>
void CategoricalBackward(const ConstRef<S>& logp, const Eigen::Ref<const Eigen::VectorXi>& actions,
                         const ConstVecRef<S>& entropy, const ConstVecRef<S>& g_logp,
                         const ConstVecRef<S>& g_entropy, MatX<S>* dlogits) {
  const Eigen::Index n = logp.rows();
  EnsureShape(dlogits, n, logp.cols());
  // Column by column, so every operation runs over contiguous memory.
  for (Eigen::Index k = 0; k < logp.cols(); ++k) {
    const auto lp = logp.col(k).array();
    dlogits->col(k).array() =
        -lp.exp() * (g_logp.array() + g_entropy.array() * (lp + entropy.array()));
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (g_logp(i) != S(0)) (*dlogits)(i, actions(i)) += g_logp(i);
  }
}

#define UAVLOC_INSTANTIATE(S)                                                              \
  template void LogSoftmax<S>(const ConstRef<S>&, MatX<S>*, VecX<S>*);                     \
  template void Entropy<S>(const ConstRef<S>&, VecX<S>*);                                  \
  template void CategoricalBackward<S>(                                                    \
      const ConstRef<S>&, const Eigen::Ref<const Eigen::VectorXi>&, const ConstVecRef<S>&, \
      const ConstVecRef<S>&, const ConstVecRef<S>&, MatX<S>*);
UAVLOC_INSTANTIATE(float)
UAVLOC_INSTANTIATE(double)
#undef UAVLOC_INSTANTIATE

}  // namespace uavloc::nn
