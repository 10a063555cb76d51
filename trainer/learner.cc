#include "trainer/learner.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "agent/view/drone_view.h"
#include "agent/learned/learned_policy.h"
#include "common/nn/serialize.h"
#include "common/proto_io.h"

namespace uavloc {

namespace {

std::string Describe(const nn::NetConfig& c) {
  return "LSTM " + std::to_string(c.recurrent ? c.lstm_hidden : 0) +
         (c.separate_critic_lstm ? " + critic LSTM" : "") + ", heads " +
         std::to_string(c.head_hidden);
}

}  // namespace

Learner::Learner(const proto::Config& config, int obs_dim)
    : config_(config),
      net_(nn::NetConfigFromProto(config.learner(), obs_dim)),
      step_(config.learner(), net_.num_params()) {
  std::mt19937_64 init_rng(config.seed() ^ 0x1a2b3c4d5e6fULL);
  net_.Init(&init_rng);
  const std::string& init = config.learner().init_policy();
  if (init.empty()) return;
  const nn::Network from = LoadPolicyNetwork(init);
  const nn::NetConfig a = from.config(), b = net_.config();
  if (a.lstm_hidden != b.lstm_hidden || a.head_hidden != b.head_hidden ||
      a.recurrent != b.recurrent || a.separate_critic_lstm != b.separate_critic_lstm) {
    throw std::invalid_argument(
        "learner.init_policy " + init + ": its network (" + Describe(a) +
        ") differs from this config's (" + Describe(b) + "); expected the same sizes");
  }
  // A policy trained with fewer input groups is widened: the new inputs start
  // at zero weight, so it acts as it did (env.joint_belief_inputs).
  try {
    const std::vector<int> columns =
        InputColumnsIn(InputGroupsOfWidth(a.obs_dim), InputGroupsOfWidth(b.obs_dim));
    nn::CopyWidened(from, columns, &net_);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("learner.init_policy " + init + ": " + e.what());
  }
}

double Learner::Apply(float* grad, int64_t env_steps) {
  const double norm = step_.Apply(net_.params(), grad, env_steps);
  ++version_;
  return norm;
}

void Learner::PolicyToProto(int64_t env_steps, proto::PolicyPb* policy) const {
  *policy->mutable_config() = config_;
  nn::ParamsToProto(net_, policy);
  policy->set_version(version_);
  policy->set_env_steps(env_steps);
}

void Learner::WriteCheckpoint(const std::string& path, const Counters& counters,
                              const std::mt19937_64* rng,
                              const RunningMeanStd* returns) const {
  proto::Checkpoint ckpt;
  PolicyToProto(counters.env_steps, ckpt.mutable_policy());
  nn::AdamToProto(step_.adam(), ckpt.mutable_adam());
  ckpt.set_env_steps(counters.env_steps);
  ckpt.set_updates(counters.updates);
  ckpt.set_episodes(counters.episodes);
  ckpt.set_next_eval_env_steps(counters.next_eval);
  if (rng != nullptr) {
    std::ostringstream out;  // the standard's textual engine state: exact
    out << *rng;
    ckpt.set_rng_state(out.str());
  }
  if (returns != nullptr) {
    ckpt.set_return_running_mean(returns->mean);
    ckpt.set_return_running_var(returns->var);
    ckpt.set_return_running_count(returns->count);
  }
  WriteProtoAtomic(path, ckpt);
}

void Learner::SavePolicy(const std::string& path, int64_t env_steps) const {
  proto::PolicyPb policy;  // no Adam state: it is twice the size of the weights
  PolicyToProto(env_steps, &policy);
  WriteProtoAtomic(path, policy);
}

Learner::Counters Learner::Resume(const std::string& path, std::mt19937_64* rng,
                                  RunningMeanStd* returns) {
  proto::Checkpoint ckpt;
  ReadProto(path, &ckpt);
  Load(ckpt, path);
  if (rng != nullptr) {
    std::istringstream in(ckpt.rng_state());
    in >> *rng;
    if (!in) throw std::invalid_argument(path + ": bad rng_state");
  }
  if (returns != nullptr)
    *returns = {ckpt.return_running_mean(), ckpt.return_running_var(), ckpt.return_running_count()};
  return {ckpt.env_steps(), ckpt.updates(), ckpt.episodes(), ckpt.next_eval_env_steps()};
}

void Learner::Load(const proto::Checkpoint& ckpt, const std::string& source) {
  try {
    nn::ParamsFromProto(ckpt.policy(), &net_);
    nn::AdamFromProto(ckpt.adam(), &step_.adam());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  version_ = ckpt.policy().version();
}

}  // namespace uavloc
