// One drone's agent over the B envs of its world (DESIGN §1), without any bus:
// the agent process (agent/node/agent_node.cc) feeds it the world's readings and
// its peers' MapDeltas and sends what it produces (actions, its own MapDeltas,
// per-minibatch PPO gradients). It is the in-process SwarmCollector + the
// gradient half of PpoTrainer::Update, cut down to one drone: the per-drone
// step and the minibatch gradient are the same code (agent/learned/drone_steps.h), so
// with one drone per world the rollout, the GAE and every minibatch gradient
// equal the in-process ones bit for bit
// (DD-PPO, Wijmans et al. 2020: each worker computes gradients on its own
// experience; the trainer averages them).
//
// Life of one world tick t (obs = the world's ObservationMsg for this drone):
//   BeginTick(obs)        rewards of the step that produced obs (DroneView::
//                         OnStep), episode bookkeeping; opens exchange phase 0
//   while (exchanging()): publish outgoing(); AddPeerDelta(...) for every
//                         peer delta that arrives (any time, any tick) until
//                         PeersReady() or a timeout; CompleteExchange()
//   if (rollout_ready()): for k < rounds_per_update(): ComputeGradient(k) ->
//                         trainer -> SetWeights(next version); FinishUpdate()
//   Act()                 the batched policy step; returns the ActionMsg.
// A tick has two exchange phases when some env hit the time limit: phase 0
// carries the final-step deltas (its bootstrap observation needs the peers'
// final cells, as in-process), phase 1 the first deltas of the new episodes.
// Otherwise one phase carries both step and reset deltas. Peers send the same
// number of MapDeltaMsgs per tick (the done / truncated flags are the swarm's),
// so the second message of a tick from a peer is its phase 1. Deltas are
// buffered and merged only when this agent reaches their (tick, phase): a
// fast peer's delta must not change the replica before this agent's reward of
// that step is computed (DroneView order: OnStep, merge, Observe).
// With env.links a delta merges only when the world's reading says its link
// was up (SensorReading::heard, DroneView::Hears), as in process, so limited
// links stay bit for bit the in-process result.
// env.map_delta_drop is applied on receipt with the agent's own generator and
// env.map_delta_delay delays the merge by that many ticks (the in-process
// DeltaExchange draws differ, so degraded sharing is statistically, not
// bitwise, the same).
//
// Late joining: when the caller allows a gap (BeginTick's allow_gap), an
// agent whose first observation is not tick 0, or that missed ticks (the
// world went on without it after declaring it gone), follows each env from
// its next reset (until then the drone is padding there) and starts
// collecting at the next tick that is a multiple of T, aligned with the other
// agents of its world. Without allow_gap such an observation is refused as a
// wrong tick (a fresh agent then waits for tick 0).
//
// Thread safety: none; one thread drives it. Setup errors throw
// std::invalid_argument; per-tick input is checked and rejected, never thrown.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "agent/learned/drone_steps.h"
#include "agent/view/drone_view.h"
#include "agent/learned/rollout.h"
#include "common/bus/messages.h"
#include "common/nn/network.h"
#include "common/nn/ppo_loss.h"
#include "common/proto/config.pb.h"

namespace uavloc {

enum class AgentMode {
  kTrain,    // sample actions, record rollouts, compute gradients
  kExecute,  // deterministic argmax, no rollout (deployment / evaluation)
};

// Why BeginTick refused an observation.
enum class TickStatus {
  kOk,
  kNotMine,    // another world's or drone's observation
  kDuplicate,  // the tick already answered: resend the last ActionMsg
  kStale,      // an older tick
  kWrongTick,  // a later tick than the next one (a gap) while rejoining is not allowed
  kBadShape,   // reading count differs from B
  kBusy,       // a tick is still being processed (exchange / update pending)
  kNoPlan,     // env.floor_plan, but an env starting an episode came without its walls
};
const char* TickStatusName(TickStatus s);

// One of this drone's finished episodes (for EpisodeStats).
struct AgentEpisode {
  int env = 0;
  int64_t episode = 0;
  bool success = false, crashed = false;
  int steps = 0;
  float episode_return = 0.f;  // raw (unscaled) return of this drone
};

class DroneAgent {
 public:
  // envs = B of the world, drones = N, 0 <= drone < N. `seed` drives action
  // sampling and minibatch shuffles (PpoTrainer's rng_: config.seed() for a
  // run that must equal the in-process one); `exchange_seed` the delta drops.
  // Throws std::invalid_argument on bad sizes.
  DroneAgent(const proto::Config& config, int world_id, int drone, int drones, int envs,
             AgentMode mode, uint64_t seed, uint64_t exchange_seed);
  DroneAgent(const DroneAgent&) = delete;
  DroneAgent& operator=(const DroneAgent&) = delete;

  // ---- weights
  const nn::Network& network() const { return net_; }
  // Copies num_params floats (false, unchanged, on a size mismatch) tagged
  // `version`, `round` and `env_steps`: the trainer's env-step counter when it
  // published them (PolicyWeightsMsg::env_steps; 0 in execution).
  bool SetWeights(std::span<const float> params, int64_t version, int64_t round, int64_t env_steps);
  int64_t version() const { return version_; }  // -1 before the first SetWeights
  int64_t round() const { return round_; }
  int64_t weights_env_steps() const { return weights_env_steps_; }
  // The env steps before the update whose rollout is (or was last) being
  // collected: those of the weights it is collected with, fixed at its first
  // tick — what the in-process trainer's counter says before it collects, so
  // the update's loss (UpdateHyper: the imitation coefficient) is the same.
  int64_t update_env_steps() const { return update_env_steps_; }

  // ---- ticks
  TickStatus BeginTick(const bus::ObservationMsg& obs, bool allow_gap = false);
  bool exchanging() const { return phase_ >= 0; }
  bool shares_map() const { return share_; }
  const bus::MapDeltaMsg& outgoing() const { return out_; }
  // Stamped on outgoing(): the incarnation of the world these episodes belong to.
  void SetWorldIncarnation(int64_t incarnation) { out_.incarnation = incarnation; }
  int phase() const { return phase_; }
  int64_t tick() const { return tick_; }
  // Buffers a peer's MapDeltaMsg; false (ignored) for another world, this
  // drone's own echo or an unknown drone id. Never throws.
  bool AddPeerDelta(const bus::MapDeltaMsg& msg);
  // True when every peer p with wait_for[p] != 0 has delivered the open phase.
  bool PeersReady(std::span<const uint8_t> wait_for) const;
  bool PeerReady(int peer) const;
  // Merges what is due, observes, opens the next phase or closes the tick.
  void CompleteExchange();
  // Episodes of this drone that ended with the last tick.
  const std::vector<AgentEpisode>& finished() const { return finished_; }

  // ---- update (train mode)
  bool rollout_ready() const { return rollout_ready_; }
  bool collecting() const { return collecting_; }  // recording aligned rollouts
  int rounds_per_update() const;
  // Minibatch gradient of round k (epoch k / minibatches; shuffles at each
  // epoch start). Writes num_params floats into out->grad and fills samples
  // (valid samples, at least 1 — an all-padding minibatch sends its zero
  // gradient with weight 1) and stats; ids and versions are left to the caller.
  void ComputeGradient(int k, bus::GradientMsg* out);
  // ComputeGradient(k) once more on the current weights, with the shuffle
  // draws of the last call: the same minibatch (the solo agent's local step
  // redoes a round when the trainer's weights turned out different).
  void RedoGradient(int k, bus::GradientMsg* out);
  void FinishUpdate() { rollout_ready_ = false; }

  // The policy step for the tick just processed (no exchange open, no update
  // pending). Train mode samples (recording the rollout), execute mode argmax.
  const bus::ActionMsg& Act();
  // After Act, while the next observation is on its way: the next policy
  // step's recurrent products (DroneSteps::PrepareAct), so the next Act only
  // adds what depends on the observation. Changes no result. Skipped when the
  // next tick ends a rollout: the update that follows changes the weights,
  // and SetWeights discards what was prepared.
  void PrepareNextAct() {
    if (!(collecting_ && (tick_ + 1) % steps_ == 0)) drone_steps_.PrepareAct(net_);
  }
  const bus::ActionMsg& last_action() const { return action_; }
  int64_t acted_tick() const { return acted_tick_; }

  int envs() const { return envs_; }
  int drones() const { return drones_; }
  int drone() const { return drone_; }
  int64_t dropped_deltas() const { return dropped_deltas_; }
  const DroneView& view(int env) const { return views_[size_t(env)]; }
  const float* observation(int env) const { return drone_steps_.observation(env); }

 private:
  struct Pending {
    int64_t tick = -1;
    int phase = 0;
    bool used = false;
    bus::MapDeltaMsg msg;
  };
  void RecycleOutgoing();
  void TakeOwnDelta(int env, bool full, int sync_round);
  void StartEnv(int env, const SensorReading& first);  // OnReset (+ the plan) + own delta
  // env.floor_plan: the walls of each env starting an episode into plans_;
  // false if one is missing or of the wrong size.
  bool TakePlans(const bus::ObservationMsg& obs, bool every_env);
  void FinishStart(int env, const SensorReading& first);
  void RecordFinished(int env, const SensorReading& last);
  void MergeDue();
  void FinishTick();

  proto::Config config_;
  int world_id_, drone_, drones_, envs_, obs_dim_, steps_;
  AgentMode mode_;
  bool share_;
  int full_every_, delay_;
  float drop_;

  std::vector<DroneView> views_;
  std::vector<uint8_t> started_;  // env has an episode this agent follows
  std::vector<uint8_t> done_, starting_;
  std::vector<SensorReading> first_;  // first reading of envs starting this tick
  std::vector<Grid> plans_;           // env.floor_plan: the walls of each env's episode
  std::vector<SensorReading> last_;   // readings of the tick being processed

  nn::Network net_;
  DroneSteps drone_steps_;  // one row per env
  std::unique_ptr<Rollout> rollout_;
  GradientScratch scratch_;
  std::mt19937_64 rng_, drop_rng_;
  std::mt19937_64 rng_before_gradient_;  // rng_ when the last ComputeGradient began
  int64_t version_ = -1, round_ = 0;
  int64_t weights_env_steps_ = 0, update_env_steps_ = 0;

  int64_t tick_ = -1, acted_tick_ = -1;
  int acted_step_ = -1;  // rollout step of the last Act, -1 when not recording
  bool collecting_ = false, rollout_ready_ = false, two_phase_ = false;
  int phase_ = -1;
  bus::MapDeltaMsg out_;
  std::vector<MapDelta> delta_pool_;  // [env]: buffers lent to out_.env
  bus::ActionMsg action_;
  std::vector<AgentEpisode> finished_;
  // Peer deltas: last (tick, phase) seen per drone, and the buffered messages.
  std::vector<int64_t> peer_tick_;
  std::vector<int> peer_phase_;
  std::vector<Pending> pending_;
  std::vector<Pending*> due_;  // MergeDue's scratch
  int64_t dropped_deltas_ = 0;
  // Statistics of the rollout being collected (GradientMsg.stats).
  int rollout_episodes_ = 0;
  double rollout_reward_sum_ = 0, rollout_reward_n_ = 0, explained_variance_ = 0;
};

}  // namespace uavloc
