#include "common/nn/lstm.h"

namespace uavloc::nn {
namespace {

using Eigen::Index;

// Column j of a column-major block as an array of n contiguous values.
template <typename T>
struct Cols {
  T* data;
  Index ld, n;
  auto operator()(Index j) const {
    return Eigen::Map<
        std::conditional_t<std::is_const_v<T>, const Eigen::Array<std::remove_const_t<T>, -1, 1>,
                           Eigen::Array<std::remove_const_t<T>, -1, 1>>>(data + j * ld, n);
  }
};
// A per-row vector (e.g. the reset mask of one step) as an array.
template <typename S>
auto RowVec(const S* p, Index n) {
  return Eigen::Map<const Eigen::Array<S, -1, 1>>(p, n);
}
template <typename M>
auto ColsOf(M& m) {
  return Cols<std::remove_reference_t<decltype(*m.data())>>{m.data(), m.outerStride(), m.rows()};
}

// sigmoid(x) = (1 + tanh(x/2)) / 2: Eigen vectorises tanh, and this form never
// overflows.
template <typename X>
auto Sigmoid(const X& x) {
  using S = typename X::Scalar;
  return (x * S(0.5)).tanh() * S(0.5) + S(0.5);
}

// Forward cell update for n rows. g (n x 4H) holds z on entry and the
// activations i f g o on exit; c_prev rows are scaled by keep (null = 1).
// c and c_prev may alias (in-place rollout step). tanh_c may be null.
template <typename S>
void CellForward(Index n, Index hidden, MutRef<S> g, const S* c_prev, Index ld_cp, const S* keep,
                 MutRef<S> c, S* tanh_c, Index ld_tc, MutRef<S> h) {
  const auto G = ColsOf(g), C = ColsOf(c), Hh = ColsOf(h);
  const Cols<const S> CP{c_prev, ld_cp, n};
  const Cols<S> TC{tanh_c, ld_tc, n};
  const auto keep_rows = RowVec(keep, keep != nullptr ? n : 0);
  for (Index j = 0; j < hidden; ++j) {
    auto zi = G(j), zf = G(hidden + j), zg = G(2 * hidden + j), zo = G(3 * hidden + j);
    zi = Sigmoid(zi);
    zf = Sigmoid(zf);
    zg = zg.tanh();
    zo = Sigmoid(zo);
    auto cj = C(j);
    if (keep != nullptr) {
      cj = zf * CP(j) * keep_rows + zi * zg;
    } else {
      cj = zf * CP(j) + zi * zg;
    }
    if (tanh_c != nullptr) {
      auto tj = TC(j);
      tj = cj.tanh();
      Hh(j) = zo * tj;
    } else {
      Hh(j) = zo * cj.tanh();
    }
  }
}

// Backward cell update for the n rows of one step. On entry g holds the
// activations, on exit dL/dz. dh: gradient from the layers above. dh_next /
// dc_next: dL/dh_prev, dL/dc_prev of step t+1, scaled here by keep_next (the
// reset mask of step t+1) or ignored when keep_next is null (last step).
// On exit dc_next holds dL/dc_prev of this step (unmasked).
template <typename S>
void CellBackward(Index n, Index hidden, MutRef<S> g, const ConstRef<S>& tanh_c, const S* c_prev,
                  Index ld_cp, const S* keep, const ConstRef<S>& dh, const ConstRef<S>& dh_next,
                  const S* keep_next, MutRef<S> dc_next, MatX<S>* scratch) {
  const auto G = ColsOf(g), DCN = ColsOf(dc_next), SC = ColsOf(*scratch);
  const auto TC = ColsOf(tanh_c), DH = ColsOf(dh), DHN = ColsOf(dh_next);
  const Cols<const S> CP{c_prev, ld_cp, n};
  const auto keep_rows = RowVec(keep, keep != nullptr ? n : 0);
  const auto keep_next_rows = RowVec(keep_next, keep_next != nullptr ? n : 0);
  auto dhj = SC(0), dcj = SC(1), g_old = SC(2);
  for (Index j = 0; j < hidden; ++j) {
    auto ai = G(j), af = G(hidden + j), ag = G(2 * hidden + j), ao = G(3 * hidden + j);
    const auto tj = TC(j);
    if (keep_next != nullptr) {
      dhj = DH(j) + keep_next_rows * DHN(j);
      dcj = dhj * ao * (S(1) - tj * tj) + keep_next_rows * DCN(j);
    } else {
      dhj = DH(j);
      dcj = dhj * ao * (S(1) - tj * tj);
    }
    DCN(j) = dcj * af;
    g_old = ag;
    ag = dcj * ai * (S(1) - ag * ag);
    ai = dcj * g_old * ai * (S(1) - ai);
    if (keep != nullptr) {
      af = dcj * CP(j) * keep_rows * af * (S(1) - af);
    } else {
      af = dcj * CP(j) * af * (S(1) - af);
    }
    ao = dhj * tj * ao * (S(1) - ao);
  }
}

}  // namespace

template <typename S>
void LstmSequence<S>::Forward(const LstmView<const S>& w, const ConstRef<S>& x, int n_seq,
                              int seq_len, const ConstVecRef<S>& episode_start,
                              const ConstRef<S>& h0, const ConstRef<S>& c0) {
  const Index hidden = w.hidden(), rows = Index(n_seq) * seq_len;
  n_seq_ = n_seq;
  seq_len_ = seq_len;
  EnsureShape(&keep_, rows, 1);
  keep_.array() = S(1) - episode_start.array();
  EnsureShape(&c0_, n_seq, hidden);
  c0_ = c0;
  EnsureShape(&gates_, rows, 4 * hidden);
  EnsureShape(&c_, rows, hidden);
  EnsureShape(&tanh_c_, rows, hidden);
  EnsureShape(&h_prev_, rows, hidden);
  EnsureShape(&h_, rows, hidden);
  // Input projection of every step at once (bias first: one pass less than
  // product-then-bias, as the product would zero the destination itself).
  gates_.noalias() = w.b.replicate(rows, 1);
  gates_.noalias() += x * w.w_ih;
  for (int t = 0; t < seq_len; ++t) {
    const Index r = Index(t) * n_seq;
    auto hp = h_prev_.middleRows(r, n_seq);
    const auto keep = keep_.segment(r, n_seq).array();
    if (t == 0) {
      hp.array() = h0.array().colwise() * keep;
    } else {
      hp.array() = h_.middleRows(r - n_seq, n_seq).array().colwise() * keep;
    }
    auto z = gates_.middleRows(r, n_seq);
    z.noalias() += hp * w.w_hh;
    const S* cp = t == 0 ? c0_.data() : c_.data() + r - n_seq;
    const Index ld_cp = t == 0 ? c0_.outerStride() : c_.outerStride();
    CellForward<S>(n_seq, hidden, z, cp, ld_cp, keep_.data() + r, c_.middleRows(r, n_seq),
                   tanh_c_.data() + r, tanh_c_.outerStride(), h_.middleRows(r, n_seq));
  }
}

template <typename S>
void LstmSequence<S>::Backward(const LstmView<const S>& w, const ConstRef<S>& x, MatX<S>* dh,
                               LstmView<S> grads) {
  const Index hidden = w.hidden(), n = n_seq_;
  EnsureShape(&dh_next_, n, hidden);
  EnsureShape(&dc_next_, n, hidden);
  EnsureShape(&scratch_, n, 3);
  dc_next_.setZero();
  for (int t = seq_len_ - 1; t >= 0; --t) {
    const Index r = Index(t) * n;
    const S* cp = t == 0 ? c0_.data() : c_.data() + r - n;
    const Index ld_cp = t == 0 ? c0_.outerStride() : c_.outerStride();
    const S* keep_next = t + 1 < seq_len_ ? keep_.data() + r + n : nullptr;
    auto z = gates_.middleRows(r, n);
    CellBackward<S>(n, hidden, z, tanh_c_.middleRows(r, n), cp, ld_cp, keep_.data() + r,
                    dh->middleRows(r, n), dh_next_, keep_next, dc_next_, &scratch_);
    if (t > 0) dh_next_.noalias() = z * w.w_hh.transpose();
  }
  // Weight gradients of all steps as single products.
  grads.w_hh.noalias() = h_prev_.transpose() * gates_;
  grads.w_ih.noalias() = x.transpose() * gates_;
  grads.b = gates_.colwise().sum();
}

template <typename S>
void LstmRecurrentProduct(const LstmView<const S>& w, const ConstRef<S>& h, MatX<S>* recurrent) {
  EnsureShape(recurrent, h.rows(), 4 * w.hidden());
  recurrent->noalias() = h * w.w_hh;
}

template <typename S>
void LstmStep(const LstmView<const S>& w, const ConstRef<S>& x, MutRef<S> h, MutRef<S> c,
              MatX<S>* gates, MatX<S>* recurrent, bool recurrent_ready) {
  const Index hidden = w.hidden(), n = x.rows();
  if (!recurrent_ready) LstmRecurrentProduct<S>(w, h, recurrent);
  EnsureShape(gates, n, 4 * hidden);
  gates->noalias() = w.b.replicate(n, 1);
  gates->noalias() += x * w.w_ih;
  *gates += *recurrent;
  CellForward<S>(n, hidden, *gates, c.data(), c.outerStride(), nullptr, c, nullptr, 0, h);
}

template class LstmSequence<float>;
template class LstmSequence<double>;
template void LstmStep<float>(const LstmView<const float>&, const ConstRef<float>&, MutRef<float>,
                              MutRef<float>, MatX<float>*, MatX<float>*, bool);
template void LstmStep<double>(const LstmView<const double>&, const ConstRef<double>&,
                               MutRef<double>, MutRef<double>, MatX<double>*, MatX<double>*, bool);
template void LstmRecurrentProduct<float>(const LstmView<const float>&, const ConstRef<float>&,
                                          MatX<float>*);
template void LstmRecurrentProduct<double>(const LstmView<const double>&, const ConstRef<double>&,
                                           MatX<double>*);

}  // namespace uavloc::nn
