// The agent process: a solo agent's local step (topology.solo_local_step,
// config.proto). With one agent in the run the trainer's average of a round is
// that agent's gradient, weight exactly 1 (RoundAggregator::Average), so the
// agent can take the trainer's clip + Adam step itself, with the trainer's own
// code (nn::GradientStep, which the trainer's Learner::Apply takes), and go on to the next minibatch while the gradient and
// the trainer's weights travel: a round no longer waits a round trip. What
// keeps it exact: the local Adam starts where the trainer's does (both fresh at
// version 0), and every step — the last of an update too, on which the next
// rollout runs — is checked against the trainer's weights bit for bit before
// the next gradient leaves, so no gradient the trainer receives ever rests on
// weights or a rollout the trainer does not hold (Update drops a rollout that
// ran on a differing step). (class in agent_node_internal.h)
#include <cstring>

#include "agent/node/agent_node_internal.h"

namespace uavloc::node {

// Called with the first weights of a run: eligible only as the one agent of
// the topology, from a fresh trainer's version 0 (a resumed trainer's Adam
// state, or the steps a late joiner missed, cannot be known here).
void AgentNode::MaybeStartLocalStep() {
  if (local_decided_) return;  // once per process: a restarted world keeps our Adam
  local_decided_ = true;
  const auto& t = cfg_.topology();
  if (!t.solo_local_step() || t.worlds() * t.drones_per_world() != 1) return;
  if (latest_.version != 0) {
    Log("solo local step off: the trainer's first weights are version " +
        std::to_string(latest_.version) + " (a resumed run); waiting for its weights each round");
    return;
  }
  local_ = std::make_unique<nn::GradientStep>(cfg_.learner(), agent_->network().num_params());
}

// The trainer's CloseRound, here: its env-step counter once it holds this
// update's rollout (one world), Apply, as version + 1 of round + 1.
void AgentNode::TakeLocalStep() {
  const int64_t n = agent_->network().num_params();
  const auto& L = cfg_.learner();
  const int64_t env_steps =
      agent_->update_env_steps() + int64_t(L.rollout_steps()) * cfg_.topology().envs_per_world();
  const float* params = agent_->network().params();
  local_params_.assign(params, params + n);
  local_grad_.assign(grad_.grad.begin(), grad_.grad.end());
  local_->Apply(local_params_.data(), local_grad_.data(), env_steps);
  agent_->SetWeights({local_params_.data(), size_t(n)}, agent_->version() + 1,
                     agent_->round() + 1, env_steps);
  local_pending_ = true;
  ++local_steps_;
}

bool AgentNode::ConfirmLocalStep() {
  local_pending_ = false;
  const nn::Network& net = agent_->network();
  const bool same = latest_.version == agent_->version() && latest_.round == agent_->round() &&
                    latest_.env_steps == agent_->weights_env_steps() &&
                    latest_.incarnation == trainer_incarnation_ &&
                    int64_t(latest_.params.size()) == net.num_params() &&
                    std::memcmp(latest_.params.data(), net.params(),
                                sizeof(float) * latest_.params.size()) == 0;
  heartbeat_->SetVersion(latest_.version);
  if (same) return true;
  // What differs, for whoever investigates (the parameters, or the counters).
  std::string what;
  auto note = [&](const char* field, int64_t theirs, int64_t ours) {
    if (theirs != ours)
      what += std::string(what.empty() ? "" : ", ") + field + " " + std::to_string(theirs) +
              " vs our " + std::to_string(ours);
  };
  note("round", latest_.round, agent_->round());
  note("env_steps", latest_.env_steps, agent_->weights_env_steps());
  note("incarnation", latest_.incarnation, trainer_incarnation_);
  if (what.empty()) what = "the parameters";
  Log("solo local step: the trainer's weights of version " + std::to_string(latest_.version) +
      " differ from our step to version " + std::to_string(agent_->version()) + " (" + what +
      "; another build, or a round the trainer closed otherwise); following the trainer's "
      "weights, waiting for them each round from now on");
  local_.reset();
  agent_->SetWeights(latest_.params, latest_.version, latest_.round, latest_.env_steps);
  trainer_incarnation_ = latest_.incarnation;
  return false;
}

}  // namespace uavloc::node
