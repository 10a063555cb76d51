// The PPO loss and its gradient on a minibatch of sequences (Schulman et al.
// 2017, "Proximal Policy Optimization Algorithms"; recurrent as Pleines et al.
// 2022: truncated BPTT over sequences, hidden state stored at sequence start,
// reset at episode boundaries). THE function that both the in-process trainer
// and a distributed agent call; the optimiser step is separate (adam.h).
//
//   loss = -mean(min(r A, clip(r, 1-e, 1+e) A)) + value_coef * mean((V' - R)^2)
//          - entropy_coef * mean(H)
// with r = exp(logp - old_logp), A normalised per minibatch (mean 0, unbiased
// std 1, over valid samples only), V' = V or, with clip_value > 0, sb3's clipped
// old_V + clamp(V - old_V, -clip_value, clip_value); every mean runs over the
// valid (mask != 0) samples only.
//
// Optional imitation term (learner.imitation_coef; DAgger-style, Ross et al.
// 2011, "A Reduction of Imitation Learning and Structured Prediction to
// No-Regret Online Learning": the learner's own policy collects, a teacher
// labels the states it visits):
//   + imitation_coef * mean over labelled samples of -log pi(teacher | obs)
// with the teacher's move read from the sample's observation (the one-hot of
// the belief inputs' searcher at teacher_obs_col, agent/view/drone_view.h),
// or with teacher_labels from the batch's `teacher` labels (a teacher that is
// no input: learner.imitation_teacher). A valid sample is labelled when that
// slice is not all 0 (the drone decided) or its label is >= 0, and its move
// is not one the obstacle flags block (masking would give it log-probability
// -1e9; without masking it is a crash, never worth copying).
// The value head and the PPO terms are unchanged.
// Thread safety: reentrant; each thread needs its own workspace.
#pragma once

#include <span>

#include "common/nn/network.h"

namespace uavloc::nn {

// A minibatch of n_seq sequences of seq_len steps, time-major: row t*n_seq + s.
// Padding rows still run through the network (their gradient is multiplied by
// zero), so they must hold finite values: zeros are the convention.
template <typename S>
struct SequenceBatchT {
  int n_seq = 0, seq_len = 0;
  MatX<S> obs;                   // rows x obs_dim
  VecX<S> mask;                  // 1 valid, 0 padding or a crashed drone's sample
  VecX<S> episode_start;         // 1: zero the hidden state BEFORE this step
  MatX<S> h0, c0;                // n_seq x H: state before step 0 (recurrent only)
  MatX<S> critic_h0, critic_c0;  // n_seq x H, separate_critic_lstm only
  Eigen::VectorXi actions;       // in [0, actions) where mask != 0; any value elsewhere
  Eigen::VectorXi teacher;       // the teacher's move, -1 = none (PpoHyper::teacher_labels)
  // rows x 8 (one per move): the teacher's distribution over the moves
  // (PpoHyper::soft_teacher_targets); a row of zeros = its move alone. Resize
  // leaves it 0 rows (no soft labels), so batches without them add no work.
  MatX<S> teacher_target;
  VecX<S> old_logp, old_values, advantages, returns;
  int rows() const { return n_seq * seq_len; }
  // Shapes every field for `config` (zero-filled); keeps buffers of equal size.
  void Resize(const NetConfig& config, int n_seq, int seq_len);
};

struct PpoHyper {
  float clip = 0.2f;  // policy ratio clip range e
  float value_coef = 0.5f;
  float entropy_coef = 0.01f;
  bool normalize_advantage = true;
  float clip_value = 0.0f;  // 0 = no value clipping
  // Imitation (header comment): this minibatch's coefficient (0 = no term;
  // the schedule is the caller's, agent/learned/drone_steps.h UpdateHyper) and the
  // first of the 8 teacher columns of obs (-1 = no labels). With a column
  // and coefficient 0 the term's statistics are still reported and the
  // gradient is bit-identical to the one without a column.
  float imitation_coef = 0.0f;
  int teacher_obs_col = -1;
  // The teacher's moves are the batch's `teacher` labels, not obs columns
  // (teacher_obs_col is then ignored).
  bool teacher_labels = false;
  // With teacher_labels: a row's teacher_target, where it has one, replaces
  // the one-hot of its move: -sum_k p_k log pi_k (learner.imitation_temperature
  // > 0). Moves the row masks are left out of p, which is renormalised.
  bool soft_teacher_targets = false;
};
// The learner's fields; imitation_coef and teacher_obs_col stay 0 and -1:
// they depend on the run's progress and inputs (agent/learned/drone_steps.h UpdateHyper).
PpoHyper PpoHyperFromProto(const proto::LearnerConfig& learner);

// The minibatch-wide terms of the loss: its number of valid samples (every
// mean divides by it) and the advantage normalisation (A - shift) * scale.
// A minibatch computed in parts (agent/learned/drone_steps.h MinibatchGradient) takes
// them over all its parts, so the parts' gradients sum to the minibatch's.
// n_labelled: valid samples with a teacher label (the imitation mean's
// divisor; 0 without hyper.teacher_obs_col).
struct MinibatchNorm {
  int n_valid = 0;
  double adv_shift = 0, adv_scale = 1;
  int n_labelled = 0;
};
// Over the valid samples of `parts`, in part order, then row order.
template <typename S>
MinibatchNorm MinibatchNormOf(std::span<const SequenceBatchT<S>* const> parts,
                              const PpoHyper& hyper);

// Means over the valid samples of the minibatch (all 0 when n_valid == 0).
// Computed on a part with a MinibatchNorm, they are the part's share of the
// minibatch's means (sums / norm.n_valid: the parts' stats add up) and
// n_valid is the part's count.
// The imitation statistics are means over the labelled samples instead
// (sums / norm.n_labelled on a part; 0 when none is labelled), and loss
// includes imitation_coef * imitation_loss.
struct LossStats {
  double loss = 0, policy_loss = 0, value_loss = 0, entropy = 0;
  double approx_kl = 0;      // mean((r - 1) - log r)
  double clip_fraction = 0;  // share of samples with |r - 1| > clip
  int n_valid = 0;
  double imitation_loss = 0;     // mean(-log pi(teacher | obs))
  double teacher_agreement = 0;  // share whose argmax logit is the teacher's move
  int n_labelled = 0;
};

// The teacher's move of row i of `batch` (0..7), or -1 when the row carries
// no label (padding, all-0 slice, blocked move; header comment) or when
// teacher_obs_col < 0. The first maximum of the slice, as Eigen's maxCoeff.
template <typename S>
int TeacherAction(const SequenceBatchT<S>& batch, Eigen::Index i, int teacher_obs_col);
// The teacher's move of row i as `hyper` says where it is: the batch's label
// with hyper.teacher_labels (-1 for padding, no label or a blocked move),
// else TeacherAction at hyper.teacher_obs_col.
template <typename S>
int TeacherMove(const SequenceBatchT<S>& batch, Eigen::Index i, const PpoHyper& hyper);

// Buffers of one forward + backward pass, sized at the first call and reused.
template <typename S>
struct PpoWorkspaceT {
  LstmSequence<S> lstm, critic_lstm;
  MlpHead<S> actor, critic;
  MatX<S> masked_logits, logp, dlogits, dvalues, dh, dh_critic;
  VecX<S> entropy, g_logp, g_entropy, row_scratch;
  // Forward results (after ForwardSequences / ComputePpoGradient).
  const MatX<S>& logits() const { return masked_logits; }  // rows x actions, masked if configured
  auto values() const { return critic.output().col(0); }    // rows
};

using SequenceBatch = SequenceBatchT<float>;
using PpoWorkspace = PpoWorkspaceT<float>;

// Forward pass only: fills ws->logits() and ws->values().
// Throws std::invalid_argument naming the field whose shape does not match.
template <typename S>
void ForwardSequences(const NetworkT<S>& net, const SequenceBatchT<S>& batch, PpoWorkspaceT<S>* ws);

// Loss, statistics and dLoss/dparams, written (not added) into grad_out
// (num_params values, the layout of net.params()); all zero when no sample is
// valid. No allocation after the first call with the same shapes.
// norm: the minibatch's terms when `batch` is one part of it; null = `batch`
// is the whole minibatch (MinibatchNormOf({&batch})).
// Throws std::invalid_argument on mismatched shapes, an out-of-range action
// of a valid sample or a teacher_obs_col outside the inputs (grad_out
// untouched then; MinibatchNormOf throws the last one too).
template <typename S>
LossStats ComputePpoGradient(const NetworkT<S>& net, const SequenceBatchT<S>& batch,
                             const PpoHyper& hyper, PpoWorkspaceT<S>* ws, S* grad_out,
                             const MinibatchNorm* norm = nullptr);

}  // namespace uavloc::nn
