// The agent process: an update's rounds with the trainer — gradients out,
// weights in, following a resumed trainer (class in agent_node_internal.h).
#include "agent/node/agent_node_internal.h"

namespace uavloc::node {

void AgentNode::ApplyLatest() {
  if (have_latest_ &&
      (latest_.incarnation != trainer_incarnation_ || latest_.version > agent_->version())) {
    const bool first = agent_->version() < 0;
    if (local_pending_) {
      // Between updates a solo agent runs on its own step; weights that
      // supersede it (a resumed trainer, which keeps its own Adam state) end
      // the local steps.
      Log("solo local step off: the trainer's weights of version " +
          std::to_string(latest_.version) + " (incarnation " + std::to_string(latest_.incarnation) +
          ") supersede our step to version " + std::to_string(agent_->version()));
      local_.reset();
      local_pending_ = false;
    }
    agent_->SetWeights(latest_.params, latest_.version, latest_.round, latest_.env_steps);
    trainer_incarnation_ = latest_.incarnation;
    heartbeat_->SetVersion(latest_.version);
    if (first) MaybeStartLocalStep();
  }
}

// Weights of a newer trainer process have arrived than the ones our rollout
// was collected with (checked only once we run weights: a first join is no restart).
bool AgentNode::TrainerRestarted() const {
  return have_latest_ && trainer_incarnation_ >= 0 && latest_.incarnation > trainer_incarnation_;
}

// A resumed trainer never acknowledges the versions after its checkpoint:
// the rollout (and any gradient of it) built on them is dropped, and the next
// rollout, at the next multiple of T — the same tick for every agent of the
// world, which steps in lockstep — uses the trainer's weights.
// Ends the update without a gradient: the rollout of `version` is not
// trained on, the next one (from the next multiple of T) is collected.
void AgentNode::DropRollout(int64_t version, const std::string& why) {
  ++dropped_rollouts_;
  Log(why + ": dropping the rollout of version " + std::to_string(version) + " (" +
      std::to_string(int64_t(cfg_.learner().rollout_steps()) * agent_->envs()) + " env steps)");
  agent_->FinishUpdate();
}

Wait AgentNode::DropUpdate() {
  ++trainer_restarts_;
  if (local_) Log("solo local step off: a resumed trainer's Adam state is not ours");
  local_.reset();
  local_pending_ = false;
  DropRollout(agent_->version(), "trainer restarted (its weights are version " +
                                     std::to_string(latest_.version) + ", round " +
                                     std::to_string(latest_.round) + "), following it");
  ApplyLatest();
  StartRecovery(Clock::now(), "after the resumed trainer's weights arrived");
  return Wait::kOk;
}

Wait AgentNode::Update() {
  const int rounds = agent_->rounds_per_update();
  for (int k = 0; k < rounds; ++k) {
    if (TrainerRestarted()) return DropUpdate();
    if (!local_pending_) ApplyLatest();  // a local step already holds the next weights
    const auto t0 = Clock::now();
    agent_->ComputeGradient(k, &next_grad_);
    ++rounds_;
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    compute_ms_ += ms;
    round_compute_.Add(ms);
    if (local_pending_) {
      // The trainer's copy of the weights just used (normally here already,
      // having travelled while we computed) must match before we send.
      if (!Drain()) return Wait::kStop;
      local_waits_ += !(have_latest_ && latest_.version > grad_.policy_version);
      const Got got = AwaitWeightsNewerThan(grad_.policy_version);
      if (got == Got::kStop) return Wait::kStop;
      if (got == Got::kDropped) return Wait::kOk;
      if (!ConfirmLocalStep()) {
        // Round 0 confirms the step the rollout ran on (the last one of the
        // update before): a rollout on weights the trainer does not hold is
        // dropped, the next one runs on the trainer's. Later rounds only
        // recompute their gradient on them.
        if (k == 0) {
          DropRollout(grad_.policy_version + 1,
                      "solo local step: the rollout ran on our step, not on the trainer's weights");
          return Wait::kOk;
        }
        agent_->RedoGradient(k, &next_grad_);
      }
    }
    JoinGradientSend();
    std::swap(grad_, next_grad_);
    grad_.agent_id = agent_id_;
    grad_.world_id = world_id_;
    grad_.drone_id = drone_;
    grad_.policy_version = agent_->version();
    grad_.trainer_incarnation = trainer_incarnation_;
    grad_.round = agent_->round();
    late_join_ = false;
    weights_displaced_ = false;  // only a displacement after this send can hide our weights
    const auto writing = Clock::now();
    if (local_) {
      // The vendor serialises and sends the 1.3 MB gradient (1-2 ms with the
      // loopback delivery) on a thread of its own, while this one takes the
      // step and computes the next gradient: grad_ is only read until the
      // next round's swap joins the thread (Apply clips a copy).
      grad_send_ = std::thread([this, writing] {
        grad_w_->Write(grad_);
        round_write_.Add(std::chrono::duration<double, std::milli>(Clock::now() - writing).count());
      });
      TakeLocalStep();
      local_step_.Add(std::chrono::duration<double, std::milli>(Clock::now() - writing).count());
      // The next rollout, too, runs on the local step: the trainer's weights
      // are compared when the next update's first gradient is ready, before
      // any gradient of that rollout leaves (a mismatch drops the rollout).
      continue;
    }
    grad_w_->Write(grad_);
    const auto written = Clock::now();
    round_write_.Add(std::chrono::duration<double, std::milli>(written - writing).count());
    // Until the trainer's weights of the next version arrive.
    const Got got = AwaitWeightsNewerThan(grad_.policy_version);
    if (got == Got::kStop) return Wait::kStop;
    if (got == Got::kDropped) return Wait::kOk;
    round_trip_.Add(std::chrono::duration<double, std::milli>(Clock::now() - written).count());
  }
  if (!local_pending_) ApplyLatest();
  agent_->FinishUpdate();
  return Wait::kOk;
}

// Drains and waits until the trainer's weights are newer than `version`,
// re-sending grad_ when they do not come: a lost gradient, or weights
// displaced by a foreign sample, must not stall the round (the trainer
// answers a re-sent gradient with its weights).
AgentNode::Got AgentNode::AwaitWeightsNewerThan(int64_t version) {
  const auto resend = std::chrono::milliseconds(std::max(2000, 4 * cfg_.topology().heartbeat_ms()));
  auto sent = Clock::now();
  bool trainer_logged = false;
  for (;;) {
    if (!Drain()) return Got::kStop;
    if (TrainerRestarted()) {
      DropUpdate();
      return Got::kDropped;
    }
    if (have_latest_ && latest_.version > version) return Got::kWeights;
    const auto now = Clock::now();
    const bool displaced = weights_displaced_ && now - sent > std::chrono::milliseconds(100);
    if (displaced || now - sent > resend) {
      weights_displaced_ = false;
      JoinGradientSend();
      grad_w_->Write(grad_);
      sent = now;
      ++resends_;
    }
    if (!trainer_logged && members_.Seen(MemberRole::kTrainer, 0) &&
        !members_.Alive(MemberRole::kTrainer, 0, now)) {
      trainer_logged = true;
      Log("the trainer's heartbeats stopped; waiting for PolicyWeights of version " +
          std::to_string(version + 1));
    }
    if (!WaitInputs(weights_r_.get(), std::chrono::milliseconds(200))) return Got::kStop;
  }
}

}  // namespace uavloc::node
