// One drone's agent (contract in drone_agent.h): ticks, episode bookkeeping
// and the exchange phases; its peers' deltas are in drone_agent_exchange.cc,
// the rollout, acting and gradients in drone_agent_learn.cc. The per-drone
// step itself is DroneSteps' (one row per env), called in
// agent/learned/swarm_collector.cc's order.
#include "agent/learned/drone_agent.h"

#include <algorithm>
#include <stdexcept>

#include "common/bus/validate.h"
#include "common/config.h"
#include "common/map/wall_bits.h"

namespace uavloc {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("DroneAgent: " + what);
}

}  // namespace

const char* TickStatusName(TickStatus s) {
  switch (s) {
    case TickStatus::kOk:
      return "ok";
    case TickStatus::kNotMine:
      return "not for this drone";
    case TickStatus::kDuplicate:
      return "duplicate of the answered tick";
    case TickStatus::kStale:
      return "older tick";
    case TickStatus::kWrongTick:
      return "not the next tick";
    case TickStatus::kBadShape:
      return "reading count differs from topology.envs_per_world";
    case TickStatus::kNoPlan:
      return "env.floor_plan, but an env starting an episode came without its walls (is the "
             "world's env.floor_plan false?)";
    case TickStatus::kBusy:
      return "previous tick not finished";
  }
  return "?";
}

DroneAgent::DroneAgent(const proto::Config& config, int world_id, int drone, int drones, int envs,
                       AgentMode mode, uint64_t seed, uint64_t exchange_seed)
    : config_(config),
      world_id_(world_id),
      drone_(drone),
      drones_(drones),
      envs_(envs),
      obs_dim_(ObsDim(config)),
      steps_(config.learner().rollout_steps()),
      mode_(mode),
      share_(config.env().share_map() && drones > 1),
      full_every_(std::max(1, config.env().map_full_sync_every())),
      delay_(config.env().map_delta_delay()),
      drop_(config.env().map_delta_drop()),
      net_(nn::NetConfigFromProto(config.learner(), obs_dim_)),
      drone_steps_(config.learner(), std::clamp(envs, 1, bus::kMaxEnvs), obs_dim_,
                   DroneMaskOf(config.env())),
      rng_(seed),
      drop_rng_(exchange_seed) {
  Require(world_id >= 0 && world_id < bus::kMaxWorlds,
          "world id " + std::to_string(world_id) + " outside [0, 1024)");
  Require(drones >= 1 && drones <= bus::kMaxDrones,
          "drones " + std::to_string(drones) + " outside [1, 255]");
  Require(drone >= 0 && drone < drones,
          "drone " + std::to_string(drone) + " outside [0, " + std::to_string(drones) + ")");
  Require(envs >= 1 && envs <= bus::kMaxEnvs,
          "envs " + std::to_string(envs) + " outside [1, 4096]");
  const int seqs = envs * (steps_ / config.learner().seq_len());
  Require(mode != AgentMode::kTrain || config.learner().minibatches() <= seqs,
          "learner.minibatches = " + std::to_string(config.learner().minibatches()) +
              " exceeds the " + std::to_string(seqs) + " sequences of one drone's rollout");
  Require(mode != AgentMode::kTrain || !PrivilegedTeacher(config),
          "learner.imitation_teacher with env.rollout.diagnostic_true_walls: the teacher needs "
          "the true building, which a DDS agent never has (allowed: diagnostic_true_walls false, "
          "or train in-process with uavloc train)");
  DroneView view(config.env(), NeighbourInputs(config));
  if (mode == AgentMode::kTrain) view.SetTeacher(config.learner().imitation_teacher());
  views_.assign(size_t(envs), view);  // copies remake their searchers
  started_.assign(size_t(envs), 0);
  std::fill(drone_steps_.valid().begin(), drone_steps_.valid().end(), 0);  // until followed
  done_.assign(size_t(envs), 0);
  starting_.assign(size_t(envs), 0);
  first_.assign(size_t(envs), SensorReading{});
  last_.assign(size_t(envs), SensorReading{});
  drone_steps_.ResetState(net_.config());
  if (mode == AgentMode::kTrain)
    rollout_ = std::make_unique<Rollout>(steps_, envs, config.learner().seq_len(), obs_dim_,
                                         net_.config());
  peer_tick_.assign(size_t(drones), -1);
  peer_phase_.assign(size_t(drones), 0);
  delta_pool_.resize(size_t(envs));
  out_.env.reserve(size_t(envs));
  out_.world_id = action_.world_id = world_id;
  out_.drone_id = action_.drone_id = drone;
  action_.actions.assign(size_t(envs), 0);
  finished_.reserve(size_t(envs));
  if (config.env().floor_plan()) plans_.resize(size_t(envs));
}

bool DroneAgent::SetWeights(std::span<const float> params, int64_t version, int64_t round,
                            int64_t env_steps) {
  if (int64_t(params.size()) != net_.num_params()) return false;
  std::copy(params.begin(), params.end(), net_.params());
  drone_steps_.ForgetPrepared();
  version_ = version;
  round_ = round;
  weights_env_steps_ = env_steps;
  return true;
}

int DroneAgent::rounds_per_update() const {
  return config_.learner().epochs() * config_.learner().minibatches();
}

// ---------------------------------------------------------------- ticks
TickStatus DroneAgent::BeginTick(const bus::ObservationMsg& obs, bool allow_gap) {
  if (obs.world_id != world_id_ || obs.drone_id != drone_) return TickStatus::kNotMine;
  if (acted_tick_ >= 0 && obs.tick == acted_tick_) return TickStatus::kDuplicate;
  if (phase_ >= 0 || rollout_ready_ || tick_ > acted_tick_) return TickStatus::kBusy;
  if (int(obs.reading.size()) != envs_) return TickStatus::kBadShape;
  if (acted_tick_ >= 0 && obs.tick < acted_tick_) return TickStatus::kStale;
  if (obs.tick > acted_tick_ + 1 && !allow_gap) return TickStatus::kWrongTick;
  // The first observation, or a gap of lost ticks: (re)join, following each
  // env from its next reset (tick 0 starts every env).
  const bool join = acted_tick_ < 0 || obs.tick != acted_tick_ + 1;
  if (config_.env().floor_plan() && !TakePlans(obs, join && obs.tick == 0))
    return TickStatus::kNoPlan;
  if (join) {
    std::fill(started_.begin(), started_.end(), 0);
    std::fill(drone_steps_.valid().begin(), drone_steps_.valid().end(), 0);
    collecting_ = false;
    acted_step_ = -1;
  }
  tick_ = obs.tick;
  finished_.clear();
  std::copy(obs.reading.begin(), obs.reading.end(), last_.begin());
  std::fill(starting_.begin(), starting_.end(), 0);
  if (join && obs.tick == 0) {
    std::fill(starting_.begin(), starting_.end(), 1);
    std::copy(obs.reading.begin(), obs.reading.end(), first_.begin());
  }
  for (const bus::EnvReset& r : obs.reset) {
    starting_[size_t(r.env)] = 1;  // the bus validated env and ordering
    first_[size_t(r.env)] = r.reading;
  }
  // Rewards of the step our last action took (SwarmCollector::Collect).
  two_phase_ = false;
  drone_steps_.ClearStep();
  for (int e = 0; e < envs_; ++e) {
    const SensorReading& f = last_[size_t(e)];
    done_[e] = started_[e] && f.done;
    if (!started_[e]) continue;
    drone_steps_.Reward(e, views_[e], f);
    if (done_[e]) {
      RecordFinished(e, f);
      if (f.truncated) two_phase_ = true;
    }
  }
  // Phase 0: the step's deltas (and, when no env hit the time limit, the
  // first deltas of the envs that reset).
  phase_ = 0;
  out_.tick = tick_;
  RecycleOutgoing();
  for (int e = 0; e < envs_; ++e) {
    const SensorReading& f = last_[size_t(e)];
    if (started_[e] && (!done_[e] || f.truncated)) {
      TakeOwnDelta(e, f.step % full_every_ == 0, f.step / full_every_);
    } else if (!two_phase_ && starting_[e]) {
      StartEnv(e, first_[size_t(e)]);
    }
  }
  return TickStatus::kOk;
}

void DroneAgent::RecordFinished(int e, const SensorReading& last) {
  AgentEpisode& ep = finished_.emplace_back();  // capacity envs: no reallocation
  ep.env = e;
  ep.episode = last.episode;
  ep.success = last.success;
  ep.crashed = !last.active;
  ep.steps = last.step;
  ep.episode_return = drone_steps_.raw_return(e);
  ++rollout_episodes_;
}

// The outgoing entries borrow the buffers of delta_pool_[env] (swapped in,
// swapped back here), so a steady stream of deltas allocates nothing.
void DroneAgent::RecycleOutgoing() {
  for (bus::EnvMapDelta& d : out_.env) std::swap(d.delta, delta_pool_[size_t(d.env)]);
  out_.env.clear();
}

void DroneAgent::TakeOwnDelta(int e, bool full, int sync_round) {
  if (!share_) return;  // as DeltaExchange: nothing is taken when nothing is shared
  MapDelta& pooled = delta_pool_[size_t(e)];
  views_[e].replica().TakeDelta(&pooled, full, sync_round);
  if (DeltaEmpty(pooled)) return;
  bus::EnvMapDelta& d = out_.env.emplace_back();  // capacity envs: no reallocation
  d.env = e;
  std::swap(d.delta, pooled);
}

// env.floor_plan: every env starting an episode must come with its walls.
// They wait in plans_ for StartEnv (which may run a phase later); a refused
// tick starts no env, so walls it left there are replaced before they are read.
bool DroneAgent::TakePlans(const bus::ObservationMsg& obs, bool every_env) {
  size_t k = 0, reset = 0;
  for (int e = 0; e < envs_; ++e) {
    const bool resets = reset < obs.reset.size() && obs.reset[reset].env == e;
    if (!every_env && !resets) continue;
    const SensorReading& first = resets ? obs.reset[reset++].reading : obs.reading[size_t(e)];
    while (k < obs.plan.size() && obs.plan[k].env < e) ++k;
    if (k == obs.plan.size() || obs.plan[k].env != e ||
        !UnpackWalls(first.map_rows, first.map_cols, obs.plan[k].walls, &plans_[size_t(e)]))
      return false;
  }
  return true;
}

void DroneAgent::StartEnv(int e, const SensorReading& first) {
  views_[e].OnReset(first, drones_, drone_);
  if (config_.env().floor_plan()) views_[e].replica().SeedWalls(plans_[size_t(e)]);
  TakeOwnDelta(e, /*full=*/true, /*sync_round=*/0);
}

void DroneAgent::FinishStart(int e, const SensorReading& first) {
  drone_steps_.Start(e, views_[e], first);
  started_[e] = 1;
}

void DroneAgent::CompleteExchange() {
  if (phase_ < 0) return;
  MergeDue();
  if (phase_ == 0) {
    for (int e = 0; e < envs_; ++e) {
      const SensorReading& f = last_[size_t(e)];
      if (!started_[e]) continue;
      if (!done_[e]) {
        drone_steps_.Continue(e, views_[e], f);
      } else if (f.truncated) {
        // The final observation of a time-limited episode, for bootstrapping.
        drone_steps_.Final(e, views_[e], f);
      }
    }
    for (int e = 0; e < envs_; ++e)
      if (done_[e]) started_[e] = 0;
    if (two_phase_) {  // phase 1: the first deltas of the new episodes
      phase_ = 1;
      RecycleOutgoing();
      for (int e = 0; e < envs_; ++e)
        if (starting_[e]) StartEnv(e, first_[size_t(e)]);
      return;
    }
  }
  for (int e = 0; e < envs_; ++e)
    if (starting_[e]) FinishStart(e, first_[size_t(e)]);
  phase_ = -1;
  FinishTick();
}

}  // namespace uavloc
