#include "common/nn/mlp.h"

namespace uavloc::nn {

template <typename S>
void MlpHead<S>::Forward(const HeadView<const S>& w, const ConstRef<S>& x) {
  const Eigen::Index n = x.rows();
  EnsureShape(&a0_, n, w.l0.w.cols());
  EnsureShape(&a1_, n, w.l1.w.cols());
  EnsureShape(&out_, n, w.out.w.cols());
  a0_.noalias() = w.l0.b.replicate(n, 1);
  a0_.noalias() += x * w.l0.w;
  a0_.array() = a0_.array().tanh();
  a1_.noalias() = w.l1.b.replicate(n, 1);
  a1_.noalias() += a0_ * w.l1.w;
  a1_.array() = a1_.array().tanh();
  out_.noalias() = w.out.b.replicate(n, 1);
  out_.noalias() += a1_ * w.out.w;
}

template <typename S>
void MlpHead<S>::Backward(const HeadView<const S>& w, const ConstRef<S>& x, const ConstRef<S>& dout,
                          HeadView<S> grads, MatX<S>* dx, bool accumulate) {
  EnsureShape(&d1_, a1_.rows(), a1_.cols());
  EnsureShape(&d0_, a0_.rows(), a0_.cols());
  grads.out.w.noalias() = a1_.transpose() * dout;
  grads.out.b = dout.colwise().sum();
  d1_.noalias() = dout * w.out.w.transpose();
  d1_.array() *= S(1) - a1_.array().square();
  grads.l1.w.noalias() = a0_.transpose() * d1_;
  grads.l1.b = d1_.colwise().sum();
  d0_.noalias() = d1_ * w.l1.w.transpose();
  d0_.array() *= S(1) - a0_.array().square();
  grads.l0.w.noalias() = x.transpose() * d0_;
  grads.l0.b = d0_.colwise().sum();
  if (dx == nullptr) return;
  if (accumulate) {
    dx->noalias() += d0_ * w.l0.w.transpose();
  } else {
    EnsureShape(dx, x.rows(), x.cols());
    dx->noalias() = d0_ * w.l0.w.transpose();
  }
}

template class MlpHead<float>;
template class MlpHead<double>;

}  // namespace uavloc::nn
