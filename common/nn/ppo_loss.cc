#include "common/nn/ppo_loss.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/nn/action_mask.h"
#include "common/nn/categorical.h"

namespace uavloc::nn {
namespace {

void RequireShape(const char* field, Eigen::Index rows, Eigen::Index cols, Eigen::Index want_rows,
                  Eigen::Index want_cols) {
  if (rows != want_rows || cols != want_cols) {
    throw std::invalid_argument(std::string("SequenceBatch.") + field + " is " +
                                std::to_string(rows) + " x " + std::to_string(cols) +
                                ", expected " + std::to_string(want_rows) + " x " +
                                std::to_string(want_cols));
  }
}

template <typename S>
void ValidateBatch(const NetConfig& config, const SequenceBatchT<S>& b) {
  if (b.n_seq < 1 || b.seq_len < 1) {
    throw std::invalid_argument("SequenceBatch: n_seq = " + std::to_string(b.n_seq) +
                                ", seq_len = " + std::to_string(b.seq_len) + ": both must be >= 1");
  }
  const Eigen::Index n = b.rows(), hidden = config.lstm_hidden;
  RequireShape("obs", b.obs.rows(), b.obs.cols(), n, config.obs_dim);
  RequireShape("mask", b.mask.rows(), 1, n, 1);
  RequireShape("actions", b.actions.rows(), 1, n, 1);
  RequireShape("old_logp", b.old_logp.rows(), 1, n, 1);
  RequireShape("old_values", b.old_values.rows(), 1, n, 1);
  RequireShape("advantages", b.advantages.rows(), 1, n, 1);
  RequireShape("returns", b.returns.rows(), 1, n, 1);
  if (!config.recurrent) return;
  RequireShape("episode_start", b.episode_start.rows(), 1, n, 1);
  RequireShape("h0", b.h0.rows(), b.h0.cols(), b.n_seq, hidden);
  RequireShape("c0", b.c0.rows(), b.c0.cols(), b.n_seq, hidden);
  if (!config.separate_critic_lstm) return;
  RequireShape("critic_h0", b.critic_h0.rows(), b.critic_h0.cols(), b.n_seq, hidden);
  RequireShape("critic_c0", b.critic_c0.rows(), b.critic_c0.cols(), b.n_seq, hidden);
}

constexpr int kTeacherMoves = 8;  // one belief input per move, in action order

void RequireTeacherColumns(const PpoHyper& hp, Eigen::Index obs_dim, int actions) {
  if (hp.teacher_obs_col < 0 || hp.teacher_labels) return;
  if (hp.teacher_obs_col + kTeacherMoves > obs_dim || actions != kTeacherMoves) {
    throw std::invalid_argument("PpoHyper.teacher_obs_col = " + std::to_string(hp.teacher_obs_col) +
                                " with " + std::to_string(obs_dim) + " inputs and " +
                                std::to_string(actions) +
                                " actions: expected -1, or 8 actions and a column in [0, " +
                                std::to_string(obs_dim - kTeacherMoves) + "]");
  }
}

// The scalar part of the loss: per-sample coefficients of logp, entropy and
// value in dLoss (the masked mean is folded into them) and the statistics.
template <typename S>
LossStats PpoLossTerms(const SequenceBatchT<S>& b, const PpoHyper& hp, const MinibatchNorm& norm,
                       PpoWorkspaceT<S>* ws) {
  const Eigen::Index n = b.rows(), num_actions = ws->logp.cols();
  LossStats st;
  for (Eigen::Index i = 0; i < n; ++i) st.n_valid += b.mask(i) != S(0);
  EnsureShape(&ws->g_logp, n, 1);
  EnsureShape(&ws->g_entropy, n, 1);
  EnsureShape(&ws->dvalues, n, 1);
  ws->g_logp.setZero();
  ws->g_entropy.setZero();
  ws->dvalues.setZero();
  if (st.n_valid == 0) return st;
  const double adv_scale = norm.adv_scale, adv_shift = norm.adv_shift;
  const S w = S(1) / S(norm.n_valid);
  const S clip = S(hp.clip), cv = S(hp.clip_value);
  double pl = 0, vl = 0, ent = 0, kl = 0, clipped = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (b.mask(i) == S(0)) continue;
    const int a = b.actions(i);
    if (a < 0 || a >= num_actions) {
      throw std::invalid_argument("SequenceBatch.actions[" + std::to_string(i) +
                                  "] = " + std::to_string(a) + ": must be in [0, " +
                                  std::to_string(num_actions) + ") for a valid sample");
    }
    const S adv = S((b.advantages(i) - adv_shift) * adv_scale);
    const S log_ratio = ws->logp(i, a) - b.old_logp(i);
    const S ratio = std::exp(log_ratio);
    const S s1 = ratio * adv, s2 = std::clamp(ratio, S(1) - clip, S(1) + clip) * adv;
    pl -= std::min(s1, s2);
    // d(-min)/dlogp: the unclipped branch carries the gradient r A; the clipped
    // branch is constant in the parameters.
    ws->g_logp(i) = s1 <= s2 ? -w * s1 : S(0);
    clipped += std::abs(ratio - S(1)) > clip ? 1 : 0;
    kl += (ratio - S(1)) - log_ratio;
    ent += ws->entropy(i);
    ws->g_entropy(i) = -S(hp.entropy_coef) * w;
    const S v = ws->critic.output()(i, 0);
    S v_pred = v, dv_pred = S(1);
    if (cv > S(0)) {
      const S d = v - b.old_values(i);
      if (d > cv || d < -cv) dv_pred = S(0);
      v_pred = b.old_values(i) + std::clamp(d, -cv, cv);
    }
    const S err = v_pred - b.returns(i);
    vl += double(err) * err;
    ws->dvalues(i, 0) = S(hp.value_coef) * S(2) * err * dv_pred * w;
  }
  const double inv = 1.0 / norm.n_valid;
  st.policy_loss = pl * inv;
  st.value_loss = vl * inv;
  st.entropy = ent * inv;
  st.approx_kl = kl * inv;
  st.clip_fraction = clipped * inv;
  st.loss = st.policy_loss + hp.value_coef * st.value_loss - hp.entropy_coef * st.entropy;
  return st;
}

// The soft target of row i (PpoHyper::soft_teacher_targets) over the moves
// its logits do not mask, renormalised, into q; false (q untouched) where the
// row has none, or none of its mass is on an open move: the one-hot then.
template <typename S>
bool SoftTarget(const SequenceBatchT<S>& b, Eigen::Index i, const PpoHyper& hp,
                const PpoWorkspaceT<S>& ws, S* q) {
  if (!hp.soft_teacher_targets || i >= b.teacher_target.rows() ||
      b.teacher_target.cols() != kTeacherMoves || ws.logp.cols() != kTeacherMoves)
    return false;
  S sum = 0;
  for (int k = 0; k < kTeacherMoves; ++k) {
    const S p = b.teacher_target(i, k);
    const bool masked = double(ws.logits()(i, k)) <= 0.5 * kMaskedLogit;
    q[k] = p > S(0) && !masked ? p : S(0);
    sum += q[k];
  }
  if (!(sum > S(0))) return false;
  for (int k = 0; k < kTeacherMoves; ++k) q[k] /= sum;
  return true;
}

// The imitation term (header comment), after CategoricalBackward: its share
// of the statistics and, with a coefficient, its gradient added to
// ws->dlogits: d(-sum_j q_j log p_j)/dlogit_k = p_k - q_k, q the one-hot of
// the teacher's move (never masked: TeacherAction) or its soft target, and
// p_k = 0 at a masked logit.
template <typename S>
void ImitationTerms(const SequenceBatchT<S>& b, const PpoHyper& hp, const MinibatchNorm& norm,
                    PpoWorkspaceT<S>* ws, LossStats* st) {
  if ((hp.teacher_obs_col < 0 && !hp.teacher_labels) || norm.n_labelled == 0) return;
  const bool train = hp.imitation_coef > 0;
  const S g = S(hp.imitation_coef) / S(norm.n_labelled);
  const Eigen::Index num_actions = ws->logp.cols();
  double nll = 0, agree = 0;
  for (Eigen::Index i = 0; i < b.rows(); ++i) {
    const int a = TeacherMove(b, i, hp);
    if (a < 0) continue;
    ++st->n_labelled;
    S q[kTeacherMoves];
    const bool soft = SoftTarget(b, i, hp, *ws, q);
    if (soft) {
      for (int k = 0; k < kTeacherMoves; ++k)
        if (q[k] > S(0)) nll -= double(q[k]) * ws->logp(i, k);
    } else {
      nll -= ws->logp(i, a);
    }
    Eigen::Index best = 0;
    ws->logits().row(i).maxCoeff(&best);  // the first maximum, as the greedy policy
    agree += best == a ? 1 : 0;
    if (!train) continue;
    for (Eigen::Index k = 0; k < num_actions; ++k)
      ws->dlogits(i, k) += g * std::exp(ws->logp(i, k));
    if (soft) {
      for (int k = 0; k < kTeacherMoves; ++k) ws->dlogits(i, k) -= g * q[k];
    } else {
      ws->dlogits(i, a) -= g;
    }
  }
  const double inv = 1.0 / norm.n_labelled;
  st->imitation_loss = nll * inv;
  st->teacher_agreement = agree * inv;
  if (train) st->loss += hp.imitation_coef * st->imitation_loss;
}

// A teacher's move `a` of valid row i, or -1 when it is none (a < 0) or one
// the row's obstacle flags block: the one rule for both kinds of teacher.
template <typename S>
int OpenTeacherMove(const SequenceBatchT<S>& b, Eigen::Index i, int a) {
  if (a < 0 || a >= kTeacherMoves) return -1;
  const auto blocked = BlockedMoves([&](int k) { return double(b.obs(i, k)); });
  return blocked[size_t(a)] ? -1 : a;
}
}  // namespace

template <typename S>
int TeacherAction(const SequenceBatchT<S>& b, Eigen::Index i, int col) {
  if (col < 0 || b.mask(i) == S(0)) return -1;
  int best = 0;
  for (int k = 1; k < kTeacherMoves; ++k)
    if (b.obs(i, col + k) > b.obs(i, col + best)) best = k;
  if (!(b.obs(i, col + best) > S(0))) return -1;  // the drone did not decide
  return OpenTeacherMove(b, i, best);
}

template <typename S>
int TeacherMove(const SequenceBatchT<S>& b, Eigen::Index i, const PpoHyper& hp) {
  if (!hp.teacher_labels) return TeacherAction(b, i, hp.teacher_obs_col);
  if (b.mask(i) == S(0) || i >= b.teacher.size()) return -1;
  return OpenTeacherMove(b, i, b.teacher(i));
}

template <typename S>
MinibatchNorm MinibatchNormOf(std::span<const SequenceBatchT<S>* const> parts, const PpoHyper& hp) {
  MinibatchNorm out;
  double adv_mean = 0, adv_m2 = 0;
  for (const SequenceBatchT<S>* b : parts) {
    RequireTeacherColumns(hp, b->obs.cols(), kTeacherMoves);
    for (Eigen::Index i = 0; i < b->rows(); ++i) {
      if (b->mask(i) == S(0)) continue;
      ++out.n_valid;
      adv_mean += b->advantages(i);
      out.n_labelled += TeacherMove(*b, i, hp) >= 0 ? 1 : 0;
    }
  }
  if (out.n_valid == 0) return out;
  adv_mean /= out.n_valid;
  for (const SequenceBatchT<S>* b : parts) {
    for (Eigen::Index i = 0; i < b->rows(); ++i) {
      const double d = b->advantages(i) - adv_mean;
      if (b->mask(i) != S(0)) adv_m2 += d * d;
    }
  }
  // torch's unbiased std, as sb3; a single sample is left unnormalised.
  if (hp.normalize_advantage && out.n_valid > 1) {
    out.adv_scale = 1.0 / (std::sqrt(adv_m2 / (out.n_valid - 1)) + 1e-8);
    out.adv_shift = adv_mean;
  }
  return out;
}

template <typename S>
void SequenceBatchT<S>::Resize(const NetConfig& config, int n, int len) {
  n_seq = n;
  seq_len = len;
  const int r = n * len, hidden = config.recurrent ? config.lstm_hidden : 0;
  const int critic = config.separate_critic_lstm ? config.lstm_hidden : 0;
  obs.setZero(r, config.obs_dim);
  mask.setZero(r);
  episode_start.setZero(r);
  h0.setZero(n, hidden);
  c0.setZero(n, hidden);
  critic_h0.setZero(n, critic);
  critic_c0.setZero(n, critic);
  actions.setZero(r);
  teacher.setConstant(r, -1);
  teacher_target.resize(0, kTeacherMoves);  // no soft labels unless a gatherer sizes it
  old_logp.setZero(r);
  old_values.setZero(r);
  advantages.setZero(r);
  returns.setZero(r);
}

PpoHyper PpoHyperFromProto(const proto::LearnerConfig& learner) {
  PpoHyper h;
  h.clip = learner.clip();
  h.value_coef = learner.value_coef();
  h.entropy_coef = learner.entropy_coef();
  h.normalize_advantage = learner.normalize_advantage();
  h.clip_value = learner.clip_value();
  return h;
}

template <typename S>
void ForwardSequences(const NetworkT<S>& net, const SequenceBatchT<S>& b, PpoWorkspaceT<S>* ws) {
  const NetConfig& config = net.config();
  ValidateBatch(config, b);
  const S* p = net.params();
  if (!config.recurrent) {
    ws->actor.Forward(net.HeadAt(p, false), b.obs);
    ws->critic.Forward(net.HeadAt(p, true), b.obs);
  } else {
    ws->lstm.Forward(net.LstmAt(p, false), b.obs, b.n_seq, b.seq_len, b.episode_start, b.h0, b.c0);
    ws->actor.Forward(net.HeadAt(p, false), ws->lstm.output());
    if (config.separate_critic_lstm) {
      ws->critic_lstm.Forward(net.LstmAt(p, true), b.obs, b.n_seq, b.seq_len, b.episode_start,
                              b.critic_h0, b.critic_c0);
      ws->critic.Forward(net.HeadAt(p, true), ws->critic_lstm.output());
    } else {
      ws->critic.Forward(net.HeadAt(p, true), ws->lstm.output());
    }
  }
  // The mask is a constant of the observation, so the backward pass simply
  // starts from dL/d(actor output) = dL/d(masked logits).
  ws->masked_logits = ws->actor.output();
  if (config.mask_blocked_actions) MaskBlockedActions<S>(b.obs, &ws->masked_logits);
}

template <typename S>
LossStats ComputePpoGradient(const NetworkT<S>& net, const SequenceBatchT<S>& b,
                             const PpoHyper& hyper, PpoWorkspaceT<S>* ws, S* grad_out,
                             const MinibatchNorm* norm) {
  RequireTeacherColumns(hyper, net.config().obs_dim, net.config().actions);
  ForwardSequences(net, b, ws);
  LogSoftmax<S>(ws->logits(), &ws->logp, &ws->row_scratch);
  Entropy<S>(ws->logp, &ws->entropy);
  const SequenceBatchT<S>* whole[] = {&b};
  const MinibatchNorm mb = norm ? *norm : MinibatchNormOf<S>(whole, hyper);
  LossStats stats = PpoLossTerms(b, hyper, mb, ws);
  if (stats.n_valid == 0) {
    Eigen::Map<VecX<S>>(grad_out, net.num_params()).setZero();
    return stats;
  }
  CategoricalBackward<S>(ws->logp, b.actions, ws->entropy, ws->g_logp, ws->g_entropy, &ws->dlogits);
  ImitationTerms(b, hyper, mb, ws, &stats);

  const NetConfig& config = net.config();
  const S* p = net.params();
  const auto actor_w = net.HeadAt(p, false), critic_w = net.HeadAt(p, true);
  const auto actor_g = net.HeadAt(grad_out, false), critic_g = net.HeadAt(grad_out, true);
  if (!config.recurrent) {
    ws->actor.Backward(actor_w, b.obs, ws->dlogits, actor_g, nullptr, false);
    ws->critic.Backward(critic_w, b.obs, ws->dvalues, critic_g, nullptr, false);
    return stats;
  }
  ws->actor.Backward(actor_w, ws->lstm.output(), ws->dlogits, actor_g, &ws->dh, false);
  if (config.separate_critic_lstm) {
    ws->critic.Backward(critic_w, ws->critic_lstm.output(), ws->dvalues, critic_g, &ws->dh_critic,
                        false);
    ws->critic_lstm.Backward(net.LstmAt(p, true), b.obs, &ws->dh_critic,
                             net.LstmAt(grad_out, true));
  } else {
    // Shared trunk: the value loss trains the LSTM too.
    ws->critic.Backward(critic_w, ws->lstm.output(), ws->dvalues, critic_g, &ws->dh, true);
  }
  ws->lstm.Backward(net.LstmAt(p, false), b.obs, &ws->dh, net.LstmAt(grad_out, false));
  return stats;
}

#define UAVLOC_INSTANTIATE(S)                                                            \
  template struct SequenceBatchT<S>;                                                     \
  template void ForwardSequences<S>(const NetworkT<S>&, const SequenceBatchT<S>&,        \
                                    PpoWorkspaceT<S>*);                                  \
  template LossStats ComputePpoGradient<S>(const NetworkT<S>&, const SequenceBatchT<S>&, \
                                           const PpoHyper&, PpoWorkspaceT<S>*, S*,       \
                                           const MinibatchNorm*);                        \
  template MinibatchNorm MinibatchNormOf<S>(std::span<const SequenceBatchT<S>* const>,   \
                                            const PpoHyper&);                            \
  template int TeacherAction<S>(const SequenceBatchT<S>&, Eigen::Index, int);            \
  template int TeacherMove<S>(const SequenceBatchT<S>&, Eigen::Index, const PpoHyper&);
UAVLOC_INSTANTIATE(float)
UAVLOC_INSTANTIATE(double)
#undef UAVLOC_INSTANTIATE

}  // namespace uavloc::nn
