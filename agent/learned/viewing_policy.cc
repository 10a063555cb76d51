// MakeViewingPolicy and the loader of env.rollout.base_policy (viewing_policy.h).
#include "agent/learned/viewing_policy.h"

#include <stdexcept>

#include "agent/learned/learned_policy.h"
#include "agent/mask/drone_mask.h"
#include "agent/search/baselines.h"
#include "agent/view/drone_view.h"

namespace uavloc {
namespace {

class ViewingPolicy final : public Policy {
 public:
  ViewingPolicy(std::shared_ptr<const nn::Network> net, const proto::EnvConfig& env,
                std::string name)
      : net_(std::move(net)),
        name_(std::move(name)),
        mask_(DroneMaskOf(env)),
        view_(env, InputGroupsOfWidth(net_->config().obs_dim)) {
    state_.Resize(net_->config(), 1);
    obs_.setZero(1, net_->config().obs_dim);
  }

  std::string name() const override { return name_; }

  void Act(int envs, int drones, std::span<const DroneContext> ctx,
           std::span<int> actions) override {
    if (envs != 1 || drones != 1)
      throw std::invalid_argument(name_ + ": a learned rollout base flies one env of one drone; got " +
                                  std::to_string(envs) + " x " + std::to_string(drones));
    const DroneContext& c = ctx[0];
    if (c.episode_start) {
      view_.OnReset(*c.reading, 1, 0);
      state_.ResetRows(std::vector<uint8_t>{1});
    } else {
      view_.OnStep(*c.reading);
    }
    // The drone's own replica holds what the view would have merged (a floor
    // plan, peers' deltas); a simulation's is frozen, so a clone keeps its own.
    if (!simulated_) view_.replica() = *c.replica;
    view_.Observe(*c.reading, std::span<float>(obs_.data(), size_t(obs_.cols())));
    net_->Step(obs_, &state_, &logits_, &values_, &ws_);
    Eigen::Index best;
    logits_.row(0).maxCoeff(&best);
    actions[0] = int(best);
    if (mask_ != DroneMask::kOff && c.reading->active) {
      float l[kNumActions];
      for (int k = 0; k < kNumActions; ++k) l[k] = logits_(0, k);
      actions[0] = ShieldMove(l, MoveRisks(*c.reading, *c.replica, mask_), actions[0]);
    }
  }

  std::unique_ptr<Policy> Clone() const override {
    auto copy = std::make_unique<ViewingPolicy>(*this);  // the view keeps its searcher's memory
    copy->simulated_ = true;
    return copy;
  }

 private:
  std::shared_ptr<const nn::Network> net_;
  std::string name_;
  DroneMask mask_;
  DroneView view_;
  bool simulated_ = false;  // a Clone: flown in a simulation, not fed real replicas
  nn::RecurrentState state_;
  nn::MatX<float> obs_, logits_;
  nn::VecX<float> values_;
  nn::StepWorkspace ws_;
};

RolloutBaseMaker LoadRolloutBase(const proto::EnvConfig& env) {
  const std::string& path = env.rollout().base_policy();
  std::shared_ptr<const nn::Network> net;
  try {
    net = std::make_shared<const nn::Network>(LoadPolicyNetwork(path));
    MakeViewingPolicy(net, env, path);  // the view's checks of its inputs against env, once
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("env.rollout.base_policy: ") + e.what());
  }
  return [net, env, path] { return MakeViewingPolicy(net, env, path); };
}

}  // namespace

std::unique_ptr<Policy> MakeViewingPolicy(std::shared_ptr<const nn::Network> net,
                                          const proto::EnvConfig& env, const std::string& name) {
  return std::make_unique<ViewingPolicy>(std::move(net), env, name);
}

void EnableLearnedRolloutBase() { SetRolloutBaseLoader(&LoadRolloutBase); }

}  // namespace uavloc
