// The per-drone step of recurrent PPO, written once for both runtimes: the
// in-process collector (agent/learned/swarm_collector.cc: one row per env and drone
// of a VecWorld) and the DDS agent (agent/learned/drone_agent*.cc: one row per env of
// its world) keep their rows here and call these functions in the same order.
// That shared code, not two copies kept in step by hand, is what makes their
// rollouts, GAE and gradients equal bit for bit (tests/integration/
// equivalence.sh). What differs stays with the callers: how readings and the
// peers' map deltas arrive (a VecWorld and DeltaExchange in process, bus
// messages in the agent) and which episode statistics they report.
//
// One world step, per row r (DroneView order: OnStep, merge, Observe):
//   Act(net, rng, rollout, t)    policy step of every row; samples (or argmax)
//                                and records the step's inputs and actions
//   ClearStep()                  rewards and end flags of the new step are 0
//   Reward(r, view, f)           reward of the step that produced reading f
//                                and whether it ended the drone's episode
//   ... the caller merges the peers' map deltas ...
//   Continue(r, view, f)         the next observation of a running episode, or
//   Final(r, view, f)            the final one of a time-limited episode
//   Start(r, view, first)        the first observation of a new episode
//   CloseStep(net, rollout, t)   scaled rewards, end flags, bootstrap values
// and after the rollout's last step FinishRollout (GAE). An update's rounds
// then take MinibatchGradient(k) for k < epochs * minibatches.
//
// Parallel parts (learner.parallel_parts): Act steps the policy on that many
// fixed blocks of rows and MinibatchGradient sums that many partial gradients
// in part order — on the given ThreadPool (in-process training) or one after
// another without one (the DDS agent). The cut never depends on the pool, so
// both compute the same floats for any thread count.
//
// Thread safety: one thread drives it (the pool's threads only run the parts
// of one call). Sizes are the caller's to check.
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "agent/mask/drone_mask.h"
#include "agent/view/drone_view.h"
#include "agent/learned/reward_scaler.h"
#include "agent/learned/rollout.h"
#include "common/nn/network.h"
#include "common/nn/ppo_loss.h"
#include "common/proto/config.pb.h"
#include "common/thread_pool.h"

namespace uavloc {

class DroneSteps {
 public:
  // rows >= 1; every row starts an episode (start 1) and is valid.
  // mask: DroneMaskOf(env) (ShieldMove in Act).
  // pool: runs Act's parts in parallel (null = in turn); must outlive this.
  DroneSteps(const proto::LearnerConfig& learner, int rows, int obs_dim,
             DroneMask mask = DroneMask::kOff, ThreadPool* pool = nullptr);

  int rows() const { return rows_; }
  // Zeroed recurrent state for `net`'s LSTM(s), one row each.
  void ResetState(const nn::NetConfig& net);
  const nn::RecurrentState& state() const { return state_; }

  // Resets the recurrent rows that start an episode, steps `net` once for all
  // rows and picks an action per row: sampled with *rng (valid rows only), or
  // the argmax of valid rows when rng is null; padding rows take action 0.
  // With a rollout and t >= 0 the step's inputs and actions go to step t.
  // With a mask, actions() is the shielded move (ShieldMove on MoveRisks of
  // the row's last reading and replica, taken in Continue / Start) while the
  // rollout keeps the policy's pick and its log-probability.
  void Act(const nn::Network& net, std::mt19937_64* rng, Rollout* rollout, int t);
  // Computes now the part of the next Act that depends only on the recurrent
  // state (Network::PrepareRows for every part), e.g. while the next readings
  // are on their way; the next Act then takes the same floats as without it.
  // Valid until that Act, provided `net`'s parameters do not change before
  // it: whoever changes them calls ForgetPrepared (ResetState does).
  void PrepareAct(const nn::Network& net);
  void ForgetPrepared();
  const std::vector<int>& actions() const { return actions_; }

  void ClearStep();
  // The reward of the step that produced `f` (valid rows only: a padding row
  // keeps 0): a crash or the swarm's success / extinction ends the drone's
  // episode for real, a time limit is bootstrapped instead.
  void Reward(int r, DroneView& view, const SensorReading& f);
  void Continue(int r, DroneView& view, const SensorReading& f);
  void Final(int r, DroneView& view, const SensorReading& f);
  void Start(int r, DroneView& view, const SensorReading& first);

  // Step t of the rollout: rewards scaled by the running std of discounted
  // returns (before the rows whose episode ended restart theirs), end flags,
  // and V(final observation) of time-limited rows with the post-step state.
  void CloseStep(const nn::Network& net, Rollout* rollout, int t);
  // V of the observation after the rollout (without advancing the real
  // state), then the rollout's GAE.
  void FinishRollout(const nn::Network& net, Rollout* rollout);

  // Per row: unscaled reward of the last step, raw return of the episode, flags.
  std::span<const float> reward() const { return reward_; }
  float raw_return(int r) const { return raw_return_[size_t(r)]; }
  bool ended(int r) const { return terminal_[size_t(r)] || truncated_[size_t(r)]; }
  std::vector<uint8_t>& valid() { return valid_; }  // the agent pads rows it does not follow
  const float* observation(int r) const { return obs_.data() + size_t(r) * obs_dim_; }
  RewardScaler& scaler() { return scaler_; }

 private:
  void Bootstrap(const nn::Network& net, Rollout* rollout, int t);
  std::span<float> Row(std::vector<float>& v, int r) {
    return std::span(v).subspan(size_t(r) * obs_dim_, size_t(obs_dim_));
  }

  int rows_, obs_dim_;
  float gamma_, lambda_;
  bool scale_;
  RewardScaler scaler_;
  nn::RecurrentState state_;
  std::vector<float> obs_, final_obs_, reward_, raw_return_;
  std::vector<uint8_t> start_, valid_, terminal_, truncated_;
  DroneMask mask_;
  std::vector<MoveRisk> risk_;  // [row]: MoveRisks of the row's last reading
  std::vector<int> actions_;
  std::vector<int32_t> teacher_;  // [row]: the view's teacher move for obs_ (-1 = none)
  // learner.imitation_temperature (0: no soft labels) and, when > 0, the
  // view's teacher distribution for obs_ ([row][move], all 0 = none).
  float temperature_ = 0;
  std::vector<float> teacher_target_;
  void StoreTeacherLabel(int r, const DroneView& view);
  nn::MatX<float> logits_;
  nn::VecX<float> values_;
  // Act's parts: rows PartRange(rows, parts, p), each with its own buffers.
  struct Part {
    nn::StepWorkspace ws;
    nn::MatX<float> logits;
    nn::VecX<float> values;
  };
  ThreadPool* pool_;
  std::vector<Part> parts_;
  // Bootstrapping time-limited rows and the rollout's end: a small separate batch.
  nn::StepWorkspace boot_ws_;
  nn::RecurrentState boot_state_;
  nn::MatX<float> boot_obs_, boot_logits_;
  nn::VecX<float> boot_values_;
};

// Buffers of MinibatchGradient, reused across calls.
struct GradientScratch {
  std::vector<int32_t> order;
  nn::SequenceBatch batch;  // parallel_parts 1: the whole minibatch
  nn::PpoWorkspace ws;
  struct Part {  // parallel_parts > 1: consecutive slices of its sequences
    nn::SequenceBatch batch;
    nn::PpoWorkspace ws;
    std::vector<float> grad;
    nn::LossStats stats;
  };
  std::vector<Part> parts;
  std::vector<const nn::SequenceBatch*> part_batches;
};

// The loss hyperparameters of an update whose rollout starts after
// `env_steps` env steps of this run (PpoTrainer: its counter before it
// collects; DroneAgent: update_env_steps, from its weights): the learner's,
// and with learner.imitation_coef > 0 the belief inputs as teacher columns and
// the imitation coefficient of that point of its linear schedule,
//   learner.imitation_coef * max(0, 1 - env_steps / learner.imitation_env_steps)
// (full at the first update, 0 from imitation_env_steps on; the statistics
// go on after that). With learner.imitation_teacher the teacher is the views'
// (DroneView::SetTeacher), stored by Act as the rollout's labels. Without the
// option no label is read: no work added.
nn::PpoHyper UpdateHyper(const proto::Config& config, int64_t env_steps);

// The soft label of learner.imitation_temperature T > 0: out[k] =
// exp(-(costs[k] - min costs) / T), normalised, 0 where costs[k] is +inf
// (a move not priced); all 0 when `costs` is empty or none is finite (the
// teacher's move alone then). kNumActions floats each.
void SoftTeacherTarget(std::span<const float> costs, float temperature, std::span<float> out);

// The PPO gradient of round k of an update over `rollout`: epoch k /
// learner.minibatches, minibatch k % minibatches, the sequences shuffled by
// `rng` at each epoch's first minibatch (the one draw order both runtimes
// keep). With learner.parallel_parts P > 1 it is the sum, in part order, of
// the gradients of P consecutive slices of the minibatch's sequences, each
// with the minibatch's advantage normalisation and valid count (so the sum
// is the minibatch's gradient up to float rounding), computed on `pool` if
// given. `hyper`: UpdateHyper of the update (the same for all its rounds).
// Writes num_params floats to `grad`; LossStats are the minibatch's.
nn::LossStats MinibatchGradient(const nn::Network& net, const Rollout& rollout,
                                const proto::LearnerConfig& learner, const nn::PpoHyper& hyper,
                                int k, std::mt19937_64& rng, GradientScratch* scratch, float* grad,
                                ThreadPool* pool = nullptr);

}  // namespace uavloc
