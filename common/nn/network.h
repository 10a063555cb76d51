// The recurrent actor-critic of DESIGN.md §3 (sb3-contrib RecurrentPPO's
// MlpLstmPolicy): observation -> LSTM(H) -> actor head H-64-tanh-64-tanh-8
// logits (categorical) and critic head H-64-tanh-64-tanh-1.
//   recurrent = false: feed-forward ablation, both heads read the observation.
//   separate_critic_lstm = true: the critic has its own LSTM (sb3-contrib's
//   default); otherwise the critic head reads the shared LSTM and the value loss
//   trains it too (Pleines et al. 2022; sb3 would detach it instead).
//
// All parameters live in ONE contiguous vector in Parameters() order, so
// gradients, Adam, checkpoints and the wire format treat them as one flat array;
// layers see it through Eigen::Map views (see types.h for the matrix layout).
// Thread safety: const methods may run concurrently EXCEPT the Step overloads
// that use the internal workspace (mutable); give each thread its own
// StepWorkspace, or its own Network.
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "common/nn/lstm.h"
#include "common/nn/mlp.h"
#include "common/nn/types.h"
#include "common/proto/config.pb.h"

namespace uavloc::nn {

struct NetConfig {
  int obs_dim = 0;                    // 17, or 21 with neighbour inputs
  int lstm_hidden = 256;              // H
  int head_hidden = 64;               // width of both hidden layers of each head
  int actions = 8;                    // categorical logits
  bool recurrent = true;              // false: no LSTM, heads read the observation
  bool separate_critic_lstm = false;  // a second LSTM for the critic
  bool mask_blocked_actions = false;  // logits of moves the obstacle flags forbid -> ~-inf
  // Throws std::invalid_argument naming the field and its allowed range.
  void Validate() const;
};

// learner.lstm_hidden / head_hidden / recurrent / separate_critic_lstm /
// mask_blocked_actions.
NetConfig NetConfigFromProto(const proto::LearnerConfig& learner, int obs_dim);

// One named tensor of the flat parameter vector. Memory is a column-major
// rows x cols matrix == row-major `shape` (torch convention [out, in]; [n] for a bias).
struct ParamSpec {
  std::string name;
  std::vector<int> shape;
  int rows = 0, cols = 0;
  int64_t offset = 0;  // first element in the flat vector
  int64_t size() const { return int64_t(rows) * cols; }
};

// Hidden state of the rollout: one row per environment (B rows).
template <typename S>
struct RecurrentStateT {
  MatX<S> h, c;                // B x H of the (actor or shared) LSTM; B x 0 if feed-forward
  MatX<S> critic_h, critic_c;  // B x H of the critic LSTM; B x 0 unless separate
  // Allocates B rows for `config` and zeroes them.
  void Resize(const NetConfig& config, int batch);
  void SetZero();
  // Zero the state of environment b (its episode starts at the next Step).
  // These two throw std::invalid_argument on a row or size outside the batch.
  void ResetRow(int b);
  // Zero every row b with episode_start[b] != 0 (size B).
  void ResetRows(std::span<const uint8_t> episode_start);
};

// Scratch of Network::Step; sized at the first call, reused afterwards.
template <typename S>
struct StepWorkspaceT {
  MatX<S> obs;    // copy of row-major observations (StepRows)
  MatX<S> gates;  // B x 4H
  // B x 4H: h W_hh of the actor's (and a separate critic's) LSTM, from
  // PrepareRows when recurrent_ready; the next step of these rows uses it.
  MatX<S> recurrent, critic_recurrent;
  bool recurrent_ready = false;
  MlpHead<S> actor, critic;
};

template <typename S>
class NetworkT {
 public:
  // Zero parameters; call Init. Throws std::invalid_argument on a bad config.
  explicit NetworkT(const NetConfig& config);

  // Orthogonal init (sb3 style): gain sqrt(2) for the head hidden layers, 0.01
  // for the policy output, 1 for the value output and the LSTM weights; all
  // biases 0. Draws in Parameters() order.
  void Init(std::mt19937_64* rng);

  const NetConfig& config() const { return config_; }
  int64_t num_params() const { return params_.size(); }
  S* params() { return params_.data(); }
  const S* params() const { return params_.data(); }
  VecX<S>& param_vector() { return params_; }
  const VecX<S>& param_vector() const { return params_; }
  const std::vector<ParamSpec>& Parameters() const { return specs_; }
  std::vector<std::string> ParameterNames() const;
  std::vector<std::vector<int>> ParameterShapes() const;

  // Same architecture and parameters in another scalar type (tests: double).
  template <typename T>
  NetworkT<T> Cast() const {
    NetworkT<T> out(config_);
    out.param_vector() = params_.template cast<T>();
    return out;
  }

  // One rollout step for B environments, batched. obs: B x obs_dim. Updates
  // `state` (ignored and may be null when feed-forward) and writes logits
  // (B x actions) and values (B). Rows whose episode starts must have been
  // zeroed first (RecurrentState::ResetRows). No allocation after the first call
  // with a given B. Throws std::invalid_argument on mismatched shapes.
  void Step(const ConstRef<S>& obs, RecurrentStateT<S>* state, MatX<S>* logits, VecX<S>* values,
            StepWorkspaceT<S>* ws) const;
  // Same, with the internal workspace: not safe to call concurrently.
  void Step(const ConstRef<S>& obs, RecurrentStateT<S>* state, MatX<S>* logits,
            VecX<S>* values) const {
    Step(obs, state, logits, values, &step_ws_);
  }
  // obs_rows: B contiguous rows of obs_dim values (row-major), e.g. the agent's
  // observation buffer. Uses the internal workspace.
  void StepRows(const S* obs_rows, int batch, RecurrentStateT<S>* state, MatX<S>* logits,
                VecX<S>* values) const {
    StepRows(obs_rows, 0, batch, state, logits, values, &step_ws_);
  }
  // The same for the block of rows [row0, row0 + batch) of a larger `state`
  // (obs_rows = that block's first observation): only those rows of the state
  // change. Blocks that do not overlap may be stepped concurrently, each with
  // its own workspace and outputs (DroneSteps::Act's parallel parts).
  void StepRows(const S* obs_rows, int row0, int batch, RecurrentStateT<S>* state, MatX<S>* logits,
                VecX<S>* values, StepWorkspaceT<S>* ws) const;
  // The part of the next StepRows(…, row0, batch, state, …, ws) that does not
  // depend on its observations — the recurrent products h W_hh of those rows —
  // computed now, e.g. while the observations are on their way (the DDS
  // agent). The step then takes the same floats as without it, provided that
  // neither those rows of `state` nor the parameters change in between except
  // by zeroing a row whose episode starts; the caller then zeroes that row of
  // ws->recurrent (and critic_recurrent) too (h = 0: its product is +0).
  // No-op for a feed-forward network.
  void PrepareRows(int row0, int batch, const RecurrentStateT<S>& state,
                   StepWorkspaceT<S>* ws) const;

  // Views of one block of a flat vector with this network's layout: `base` is
  // params() (T = const S) or a gradient buffer (T = S).
  template <typename T>
  LstmView<T> LstmAt(T* base, bool critic) const;
  template <typename T>
  HeadView<T> HeadAt(T* base, bool critic) const;

 private:
  template <typename T>
  DenseView<T> DenseAt(T* base, int spec) const;
  // Step on rows [row0, row0 + obs.rows()) of `state`.
  void StepBlock(const ConstRef<S>& obs, RecurrentStateT<S>* state, Eigen::Index row0,
                 MatX<S>* logits, VecX<S>* values, StepWorkspaceT<S>* ws) const;
  void AddTensor(const std::string& name, int rows, int cols, bool bias);

  NetConfig config_;
  std::vector<ParamSpec> specs_;
  VecX<S> params_;
  int lstm_spec_ = -1, critic_lstm_spec_ = -1, actor_spec_ = -1, critic_spec_ = -1;
  mutable StepWorkspaceT<S> step_ws_;
};

// Production (float32) names; the T templates also exist for double (checks).
using Network = NetworkT<float>;

using RecurrentState = RecurrentStateT<float>;
using StepWorkspace = StepWorkspaceT<float>;

// Copies `from`'s parameters into `to`, a network of the same sizes reading a
// wider observation: column i of from's input is column input_column[i] of
// to's, the other input columns get zero weights, so `to` computes exactly
// what `from` did on the columns they share (learner.init_policy widened by
// new input groups). Throws std::invalid_argument when the sizes differ or
// the map does not fit.
void CopyWidened(const Network& from, std::span<const int> input_column, Network* to);

template <typename S>
template <typename T>
DenseView<T> NetworkT<S>::DenseAt(T* base, int spec) const {
  static_assert(std::is_same_v<std::remove_const_t<T>, S>);
  const ParamSpec& w = specs_[spec];
  const ParamSpec& b = specs_[spec + 1];
  return {MapOf<T, MatX<S>>(base + w.offset, w.rows, w.cols),
          MapOf<T, RowVecX<S>>(base + b.offset, b.cols)};
}

template <typename S>
template <typename T>
LstmView<T> NetworkT<S>::LstmAt(T* base, bool critic) const {
  static_assert(std::is_same_v<std::remove_const_t<T>, S>);
  const int i = critic ? critic_lstm_spec_ : lstm_spec_;
  const ParamSpec& wi = specs_[i];
  const ParamSpec& wh = specs_[i + 1];
  const ParamSpec& b = specs_[i + 2];
  return {MapOf<T, MatX<S>>(base + wi.offset, wi.rows, wi.cols),
          MapOf<T, MatX<S>>(base + wh.offset, wh.rows, wh.cols),
          MapOf<T, RowVecX<S>>(base + b.offset, b.cols)};
}

template <typename S>
template <typename T>
HeadView<T> NetworkT<S>::HeadAt(T* base, bool critic) const {
  const int i = critic ? critic_spec_ : actor_spec_;
  return {DenseAt(base, i), DenseAt(base, i + 2), DenseAt(base, i + 4)};
}

}  // namespace uavloc::nn
