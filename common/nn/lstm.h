// LSTM layer (Hochreiter & Schmidhuber 1997; gate order i, f, g, o as torch's
// nn.LSTM, one bias vector) for recurrent PPO (Pleines et al. 2022, "Memory
// gym"/"Generalization, mayhems and limits in recurrent PPO"):
//   z = x W_ih + h_prev W_hh + b,  i f o = sigmoid(z_i z_f z_o),  g = tanh(z_g)
//   c = f * c_prev + i * g,        h = o * tanh(c)
// where h_prev, c_prev are zero on rows whose episode starts at this step.
//
// Batched: each time step is one (n_seq x H)(H x 4H) product forward and one
// (n_seq x 4H)(4H x H) product backward; the input projection and the weight
// gradients of all time steps are single big products; the gate nonlinearities
// and the cell update are fused into one pass over each gate column.
// Not thread-safe per object (it owns its buffers); one per thread.
#pragma once

#include "common/nn/types.h"

namespace uavloc::nn {

// Parameters (T = const S) or gradients (T = S) of one LSTM, viewing the flat vector.
template <typename T>
struct LstmView {
  using S = std::remove_const_t<T>;
  MapOf<T, MatX<S>> w_ih;  // in x 4H
  MapOf<T, MatX<S>> w_hh;  // H x 4H
  MapOf<T, RowVecX<S>> b;  // 1 x 4H
  int hidden() const { return static_cast<int>(w_hh.rows()); }
};

// Truncated BPTT over a time-major minibatch of sequences (row t*n_seq + s).
template <typename S>
class LstmSequence {
 public:
  // x: (seq_len*n_seq) x in. episode_start: one per row, non-zero = reset the
  // state to zero before that step (so no gradient flows across it).
  // h0, c0: n_seq x H, the state before step 0 (reset too if episode_start).
  void Forward(const LstmView<const S>& w, const ConstRef<S>& x, int n_seq, int seq_len,
               const ConstVecRef<S>& episode_start, const ConstRef<S>& h0, const ConstRef<S>& c0);
  // Outputs h of every row after Forward: (seq_len*n_seq) x H.
  const MatX<S>& output() const { return h_; }
  // dh: dL/d(output) from the layers above (same shape as output()); used as
  // scratch and left unspecified. Writes (does not add) dL/dW into `grads`.
  // x must be the input given to the last Forward. dL/dh0 is not computed.
  void Backward(const LstmView<const S>& w, const ConstRef<S>& x, MatX<S>* dh, LstmView<S> grads);

 private:
  int n_seq_ = 0, seq_len_ = 0;
  VecX<S> keep_;        // 1 - episode_start, per row
  MatX<S> c0_;          // n_seq x H copy of c0 (backward needs c_prev of step 0)
  MatX<S> gates_;       // rows x 4H: pre-activations -> activations -> dL/dz
  MatX<S> c_, tanh_c_;  // rows x H
  MatX<S> h_prev_, h_;  // rows x H: masked input state and output of each step
  MatX<S> dh_next_;     // n_seq x H: dL/dh_prev of step t+1 (before masking)
  MatX<S> dc_next_;     // n_seq x H: dL/dc_prev of step t+1 (before masking)
  MatX<S> scratch_;     // n_seq x 3
};

// One rollout step for B environments: updates h, c (B x H) in place from the
// input x (B x in). `gates` is caller-owned scratch (resized to B x 4H once).
// Rows whose episode starts must have been zeroed by the caller.
//   gates = b + x W_ih + (h W_hh)
// The recurrent product h W_hh (B x 4H; ~94 % of the LSTM's multiply-adds
// with 17 inputs) is `*recurrent` when given — LstmRecurrentProduct of this h,
// computed ahead while the next input was on its way — and computed here into
// it otherwise: the same floats either way.
template <typename S>
void LstmStep(const LstmView<const S>& w, const ConstRef<S>& x, MutRef<S> h, MutRef<S> c,
              MatX<S>* gates, MatX<S>* recurrent, bool recurrent_ready);
// *recurrent = h W_hh (B x 4H), the part of the next LstmStep that does not
// depend on its input.
template <typename S>
void LstmRecurrentProduct(const LstmView<const S>& w, const ConstRef<S>& h, MatX<S>* recurrent);

}  // namespace uavloc::nn
