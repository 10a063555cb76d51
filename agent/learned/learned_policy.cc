// The learned policy: one nn::Network, one LSTM state row per (env, drone).
#include "agent/learned/learned_policy.h"

#include <algorithm>
#include <random>
#include <stdexcept>

#include "agent/view/drone_view.h"
#include "common/nn/network.h"
#include "common/nn/serialize.h"
#include "common/proto/checkpoint.pb.h"
#include "common/proto_io.h"

namespace uavloc {
namespace {

class LearnedPolicy final : public Policy {
 public:
  LearnedPolicy(nn::Network net, bool deterministic, uint64_t seed, std::string name,
                DroneMask mask)
      : net_(std::move(net)),
        deterministic_(deterministic),
        mask_(mask),
        rng_(seed),
        name_(std::move(name)) {}

  std::string name() const override { return name_; }
  int input_dim() const override { return net_.config().obs_dim; }

  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    const int rows = envs * drones;
    const int dim = net_.config().obs_dim;
    if (state_.h.rows() != rows || obs_.rows() != rows) {
      state_.Resize(net_.config(), rows);
      obs_.setZero(rows, dim);
      start_.assign(rows, 0);
    }
    for (int i = 0; i < rows; ++i) {
      start_[i] = ctx[i].episode_start ? 1 : 0;
      // A policy trained with neighbour inputs runs with a single drone (the 4
      // flags stay 0) and vice versa (extra inputs dropped).
      const int n = std::min<int>(dim, int(ctx[i].obs.size()));
      for (int k = 0; k < dim; ++k) obs_(i, k) = k < n ? ctx[i].obs[k] : 0.f;
    }
    state_.ResetRows(start_);
    net_.Step(obs_, &state_, &logits_, &values_);
    for (int i = 0; i < rows; ++i) {
      if (deterministic_) {
        Eigen::Index best;
        logits_.row(i).maxCoeff(&best);
        actions[i] = int(best);
      } else {
        actions[i] = Sample(i);
      }
      if (mask_ != DroneMask::kOff && ctx[i].reading->active) {
        float l[kNumActions];
        for (int k = 0; k < kNumActions; ++k) l[k] = logits_(i, k);
        actions[i] = ShieldMove(l, MoveRisks(*ctx[i].reading, *ctx[i].replica, mask_), actions[i]);
      }
    }
  }

 private:
  int Sample(int i) {
    const auto row = logits_.row(i);
    const float m = row.maxCoeff();
    double total = 0;
    for (int k = 0; k < row.size(); ++k) total += std::exp(double(row[k] - m));
    double u = std::uniform_real_distribution<double>(0, total)(rng_);
    for (int k = 0; k < row.size(); ++k) {
      u -= std::exp(double(row[k] - m));
      if (u <= 0) return k;
    }
    return int(row.size()) - 1;
  }

  nn::Network net_;
  bool deterministic_;
  DroneMask mask_;
  std::mt19937_64 rng_;
  std::string name_;
  nn::RecurrentState state_;
  nn::MatX<float> obs_, logits_;
  nn::VecX<float> values_;
  std::vector<uint8_t> start_;
};

}  // namespace

std::unique_ptr<Policy> MakeLearnedPolicy(const nn::Network& net, bool deterministic,
                                          uint64_t seed, const std::string& name,
                                          DroneMask mask) {
  return std::make_unique<LearnedPolicy>(net, deterministic, seed, name, mask);
}

nn::Network LoadPolicyNetwork(const std::string& path, proto::PolicyPb* meta) {
  proto::Checkpoint ckpt;
  proto::PolicyPb policy;
  // A checkpoint wraps a PolicyPb; a weights-only file is a PolicyPb.
  try {
    ReadProto(path, &ckpt);
  } catch (const std::invalid_argument&) {
  }
  if (ckpt.has_policy() && ckpt.policy().param_size() > 0) {
    policy = ckpt.policy();
  } else {
    ReadProto(path, &policy);
  }
  if (policy.param_size() == 0)
    throw std::invalid_argument(path + ": not a uavloc policy or checkpoint (no parameters)");
  // The input width is whatever the first LSTM (or head) layer was trained with.
  const auto& first = policy.param(0);
  if (first.shape_size() != 2)
    throw std::invalid_argument(path + ": tensor '" + first.name() + "' is not a matrix");
  const int obs_dim = first.shape(1);  // torch layout [out, in]
  try {
    InputGroupsOfWidth(obs_dim);  // a width no observation has cannot be run
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  nn::Network net(nn::NetConfigFromProto(policy.config().learner(), obs_dim));
  try {
    nn::ParamsFromProto(policy, &net);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  if (meta) *meta = policy;
  return net;
}

std::unique_ptr<Policy> LoadLearnedPolicy(const std::string& path, const proto::EnvConfig& env,
                                          bool deterministic, uint64_t seed) {
  nn::Network net = LoadPolicyNetwork(path, nullptr);
  return MakeLearnedPolicy(net, deterministic, seed, path, DroneMaskOf(env));
}

}  // namespace uavloc
