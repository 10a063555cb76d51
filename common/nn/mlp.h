// The actor and critic heads: in -> hidden tanh -> hidden tanh -> out (linear),
// sb3's default net_arch (64, 64) with tanh activations. Rows are samples.
// Not thread-safe per object (it owns its activation buffers); one per thread.
#pragma once

#include "common/nn/types.h"

namespace uavloc::nn {

// Parameters (T = const S) or gradients (T = S) of one dense layer.
template <typename T>
struct DenseView {
  using S = std::remove_const_t<T>;
  MapOf<T, MatX<S>> w;     // in x out
  MapOf<T, RowVecX<S>> b;  // 1 x out
};

template <typename T>
struct HeadView {
  DenseView<T> l0, l1, out;  // in->hidden, hidden->hidden, hidden->out
};

template <typename S>
class MlpHead {
 public:
  // x: N x in. Keeps the activations for Backward.
  void Forward(const HeadView<const S>& w, const ConstRef<S>& x);
  // N x out, valid after Forward.
  const MatX<S>& output() const { return out_; }
  // dout: dL/d(output), N x out; x as given to Forward. Writes (does not add)
  // dL/dW into `grads`. When dx is non-null, dL/dx is written into it
  // (accumulate = false) or added to it (accumulate = true, same shape as x).
  void Backward(const HeadView<const S>& w, const ConstRef<S>& x, const ConstRef<S>& dout,
                HeadView<S> grads, MatX<S>* dx, bool accumulate);

 private:
  MatX<S> a0_, a1_, out_;  // tanh activations of both hidden layers, linear output
  MatX<S> d0_, d1_;        // dL/dz of both hidden layers
};

}  // namespace uavloc::nn
