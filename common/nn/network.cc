#include "common/nn/network.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/nn/action_mask.h"
#include "common/nn/init.h"

namespace uavloc::nn {
namespace {

void Require(bool ok, const std::string& field, int value, const std::string& allowed) {
  if (!ok) {
    throw std::invalid_argument("NetConfig." + field + " = " + std::to_string(value) +
                                ": must be " + allowed);
  }
}

void RequireShape(const char* what, Eigen::Index rows, Eigen::Index cols, Eigen::Index want_rows,
                  Eigen::Index want_cols) {
  if (rows != want_rows || cols != want_cols) {
    throw std::invalid_argument(std::string("Network::Step: ") + what + " is " +
                                std::to_string(rows) + " x " + std::to_string(cols) +
                                ", expected " + std::to_string(want_rows) + " x " +
                                std::to_string(want_cols));
  }
}

}  // namespace

void NetConfig::Validate() const {
  Require(obs_dim >= 1 && obs_dim <= 4096, "obs_dim", obs_dim, "in [1, 4096]");
  Require(lstm_hidden >= 1 && lstm_hidden <= 4096, "lstm_hidden", lstm_hidden, "in [1, 4096]");
  Require(head_hidden >= 1 && head_hidden <= 4096, "head_hidden", head_hidden, "in [1, 4096]");
  Require(actions >= 2 && actions <= 1024, "actions", actions, "in [2, 1024]");
  Require(recurrent || !separate_critic_lstm, "separate_critic_lstm", separate_critic_lstm,
          "false when recurrent is false (no LSTM to separate)");
}

NetConfig NetConfigFromProto(const proto::LearnerConfig& learner, int obs_dim) {
  NetConfig c;
  c.obs_dim = obs_dim;
  c.lstm_hidden = learner.lstm_hidden();
  c.head_hidden = learner.head_hidden();
  c.recurrent = learner.recurrent();
  c.separate_critic_lstm = learner.separate_critic_lstm();
  c.mask_blocked_actions = learner.mask_blocked_actions();
  c.Validate();
  return c;
}

template <typename S>
void RecurrentStateT<S>::Resize(const NetConfig& config, int batch) {
  const int hidden = config.recurrent ? config.lstm_hidden : 0;
  const int critic = config.separate_critic_lstm ? config.lstm_hidden : 0;
  h.setZero(batch, hidden);
  c.setZero(batch, hidden);
  critic_h.setZero(batch, critic);
  critic_c.setZero(batch, critic);
}

template <typename S>
void RecurrentStateT<S>::SetZero() {
  h.setZero();
  c.setZero();
  critic_h.setZero();
  critic_c.setZero();
}

template <typename S>
void RecurrentStateT<S>::ResetRow(int b) {
  if (b < 0 || b >= h.rows()) {
    throw std::invalid_argument("RecurrentState::ResetRow: row " + std::to_string(b) +
                                " outside [0, " + std::to_string(h.rows()) + ")");
  }
  h.row(b).setZero();
  c.row(b).setZero();
  critic_h.row(b).setZero();
  critic_c.row(b).setZero();
}

template <typename S>
void RecurrentStateT<S>::ResetRows(std::span<const uint8_t> episode_start) {
  if (static_cast<Eigen::Index>(episode_start.size()) != h.rows()) {
    throw std::invalid_argument(
        "RecurrentState::ResetRows: " + std::to_string(episode_start.size()) + " flags for " +
        std::to_string(h.rows()) + " rows");
  }
  for (size_t b = 0; b < episode_start.size(); ++b) {
    if (episode_start[b] != 0) ResetRow(static_cast<int>(b));
  }
}

template <typename S>
NetworkT<S>::NetworkT(const NetConfig& config) : config_(config) {
  config_.Validate();
  const int in = config.obs_dim, hidden = config.lstm_hidden, g = 4 * hidden;
  for (int k = 0; k < (config.separate_critic_lstm ? 2 : (config.recurrent ? 1 : 0)); ++k) {
    (k == 0 ? lstm_spec_ : critic_lstm_spec_) = static_cast<int>(specs_.size());
    const std::string p = k == 0 ? "lstm." : "critic_lstm.";
    AddTensor(p + "weight_ih", in, g, false);
    AddTensor(p + "weight_hh", hidden, g, false);
    AddTensor(p + "bias", 1, g, true);
  }
  const int head_in = config.recurrent ? hidden : in, hh = config.head_hidden;
  for (int k = 0; k < 2; ++k) {
    (k == 0 ? actor_spec_ : critic_spec_) = static_cast<int>(specs_.size());
    const std::string p = k == 0 ? "actor." : "critic.";
    const int out = k == 0 ? config.actions : 1;
    AddTensor(p + "0.weight", head_in, hh, false);
    AddTensor(p + "0.bias", 1, hh, true);
    AddTensor(p + "1.weight", hh, hh, false);
    AddTensor(p + "1.bias", 1, hh, true);
    AddTensor(p + "2.weight", hh, out, false);
    AddTensor(p + "2.bias", 1, out, true);
  }
  params_.setZero(specs_.back().offset + specs_.back().size());
}

template <typename S>
void NetworkT<S>::AddTensor(const std::string& name, int rows, int cols, bool bias) {
  ParamSpec p;
  p.name = name;
  p.rows = rows;
  p.cols = cols;
  p.shape = bias ? std::vector<int>{cols} : std::vector<int>{cols, rows};
  p.offset = specs_.empty() ? 0 : specs_.back().offset + specs_.back().size();
  specs_.push_back(p);
}

template <typename S>
void NetworkT<S>::Init(std::mt19937_64* rng) {
  params_.setZero();
  for (int i = 0; i < static_cast<int>(specs_.size()); ++i) {
    const ParamSpec& p = specs_[i];
    if (p.shape.size() == 1) continue;  // biases stay 0
    double gain = std::sqrt(2.0);
    if (i < actor_spec_) gain = 1.0;        // LSTM weights
    if (i == actor_spec_ + 4) gain = 0.01;  // policy output
    if (i == critic_spec_ + 4) gain = 1.0;  // value output
    Eigen::Map<MatX<S>> w(params_.data() + p.offset, p.rows, p.cols);
    OrthogonalInit<S>(w, gain, rng);
  }
}

template <typename S>
std::vector<std::string> NetworkT<S>::ParameterNames() const {
  std::vector<std::string> out;
  for (const ParamSpec& p : specs_) out.push_back(p.name);
  return out;
}

template <typename S>
std::vector<std::vector<int>> NetworkT<S>::ParameterShapes() const {
  std::vector<std::vector<int>> out;
  for (const ParamSpec& p : specs_) out.push_back(p.shape);
  return out;
}

template <typename S>
void NetworkT<S>::Step(const ConstRef<S>& obs, RecurrentStateT<S>* state, MatX<S>* logits,
                       VecX<S>* values, StepWorkspaceT<S>* ws) const {
  if (config_.recurrent) {
    if (state == nullptr) throw std::invalid_argument("Network::Step: state is null");
    RequireShape("state.h", state->h.rows(), state->h.cols(), obs.rows(), config_.lstm_hidden);
  }
  StepBlock(obs, state, 0, logits, values, ws);
}

template <typename S>
void NetworkT<S>::StepBlock(const ConstRef<S>& obs, RecurrentStateT<S>* state, Eigen::Index row0,
                            MatX<S>* logits, VecX<S>* values, StepWorkspaceT<S>* ws) const {
  const Eigen::Index batch = obs.rows();
  RequireShape("obs", obs.rows(), obs.cols(), batch, config_.obs_dim);
  const S* p = params_.data();
  if (config_.recurrent) {
    if (state == nullptr) throw std::invalid_argument("Network::Step: state is null");
    const Eigen::Index rows = state->h.rows(), hidden = config_.lstm_hidden;
    if (row0 < 0 || row0 + batch > rows)
      throw std::invalid_argument("Network::Step: rows " + std::to_string(row0) + ".." +
                                  std::to_string(row0 + batch) + " outside the state's " +
                                  std::to_string(rows));
    RequireShape("state.h", rows, state->h.cols(), rows, hidden);
    RequireShape("state.c", state->c.rows(), state->c.cols(), rows, hidden);
    auto h = state->h.middleRows(row0, batch), c = state->c.middleRows(row0, batch);
    const bool ready = ws->recurrent_ready && ws->recurrent.rows() == batch;
    ws->recurrent_ready = false;  // used once: the step changes h
    LstmStep<S>(LstmAt(p, false), obs, h, c, &ws->gates, &ws->recurrent, ready);
    ws->actor.Forward(HeadAt(p, false), h);
    if (config_.separate_critic_lstm) {
      RequireShape("state.critic_h", state->critic_h.rows(), state->critic_h.cols(), rows, hidden);
      RequireShape("state.critic_c", state->critic_c.rows(), state->critic_c.cols(), rows, hidden);
      auto ch = state->critic_h.middleRows(row0, batch);
      auto cc = state->critic_c.middleRows(row0, batch);
      LstmStep<S>(LstmAt(p, true), obs, ch, cc, &ws->gates, &ws->critic_recurrent, ready);
      ws->critic.Forward(HeadAt(p, true), ch);
    } else {
      ws->critic.Forward(HeadAt(p, true), h);
    }
  } else {
    ws->actor.Forward(HeadAt(p, false), obs);
    ws->critic.Forward(HeadAt(p, true), obs);
  }
  EnsureShape(logits, batch, config_.actions);
  *logits = ws->actor.output();
  if (config_.mask_blocked_actions) MaskBlockedActions<S>(obs, logits);
  EnsureShape(values, batch, 1);
  *values = ws->critic.output().col(0);
}

template <typename S>
void NetworkT<S>::StepRows(const S* obs_rows, int row0, int batch, RecurrentStateT<S>* state,
                           MatX<S>* logits, VecX<S>* values, StepWorkspaceT<S>* ws) const {
  EnsureShape(&ws->obs, batch, config_.obs_dim);
  ws->obs = Eigen::Map<const RowMajorMatX<S>>(obs_rows, batch, config_.obs_dim);
  StepBlock(ws->obs, state, row0, logits, values, ws);
}

template <typename S>
void NetworkT<S>::PrepareRows(int row0, int batch, const RecurrentStateT<S>& state,
                              StepWorkspaceT<S>* ws) const {
  ws->recurrent_ready = false;
  if (!config_.recurrent) return;
  if (row0 < 0 || row0 + batch > state.h.rows())
    throw std::invalid_argument("Network::PrepareRows: rows " + std::to_string(row0) + ".." +
                                std::to_string(row0 + batch) + " outside the state's " +
                                std::to_string(state.h.rows()));
  const S* p = params_.data();
  LstmRecurrentProduct<S>(LstmAt(p, false), state.h.middleRows(row0, batch), &ws->recurrent);
  if (config_.separate_critic_lstm)
    LstmRecurrentProduct<S>(LstmAt(p, true), state.critic_h.middleRows(row0, batch),
                            &ws->critic_recurrent);
  ws->recurrent_ready = true;
}

void CopyWidened(const Network& from, std::span<const int> input_column, Network* to) {
  const NetConfig a = from.config(), b = to->config();
  const std::vector<ParamSpec>& fs = from.Parameters();
  const std::vector<ParamSpec>& ts = to->Parameters();
  bool fits = int(input_column.size()) == a.obs_dim && fs.size() == ts.size() &&
              a.lstm_hidden == b.lstm_hidden && a.head_hidden == b.head_hidden &&
              a.recurrent == b.recurrent && a.separate_critic_lstm == b.separate_critic_lstm &&
              a.actions == b.actions;
  for (const int c : input_column) fits = fits && c >= 0 && c < b.obs_dim;
  if (!fits)
    throw std::invalid_argument("CopyWidened: a network of " + std::to_string(a.obs_dim) +
                                " inputs and " + std::to_string(from.num_params()) +
                                " parameters does not widen into one of " +
                                std::to_string(b.obs_dim) + " inputs and " +
                                std::to_string(to->num_params()));
  to->param_vector().setZero();
  for (size_t i = 0; i < fs.size(); ++i) {
    const ParamSpec& f = fs[i];
    const ParamSpec& t = ts[i];
    const float* src = from.params() + f.offset;
    float* dst = to->params() + t.offset;
    // The tensors that read the observation (one row per input, column-major
    // rows x cols: types.h) are the first LSTM's, or without an LSTM the
    // heads' first layers; every other tensor has the same shape in both.
    const bool reads_obs =
        f.name.ends_with("weight_ih") || (!a.recurrent && f.name.ends_with(".0.weight"));
    if (!reads_obs) {
      std::copy(src, src + f.size(), dst);
      continue;
    }
    for (int col = 0; col < f.cols; ++col)
      for (int row = 0; row < f.rows; ++row)
        dst[int64_t(col) * t.rows + input_column[size_t(row)]] = src[int64_t(col) * f.rows + row];
  }
}

template struct RecurrentStateT<float>;
template struct RecurrentStateT<double>;
template class NetworkT<float>;
template class NetworkT<double>;

}  // namespace uavloc::nn
