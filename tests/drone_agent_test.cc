// DroneAgent: the bus-free agent of one drone must reproduce the in-process
// SwarmCollector + PpoTrainer maths (1 drone: bit for bit), keep its replica
// (visits, obstacles, the peers' positions) equal to the in-process
// DeltaExchange's with peers that run ahead or behind,
// and refuse semantically wrong input without throwing.
#include "agent/learned/drone_agent.h"

#include <gtest/gtest.h>

#include <cstring>

#include "agent/learned/delta_exchange.h"
#include "agent/learned/swarm_collector.h"
#include "common/config.h"
#include "common/thread_pool.h"
#include "trainer/learner.h"
#include "world/starting_plans.h"
#include "world/vec_world.h"

namespace uavloc {
namespace {

proto::Config TinyConfig(int drones) {
  proto::Config c;
  c.set_seed(7);
  c.mutable_topology()->set_drones_per_world(drones);
  c.mutable_topology()->set_envs_per_world(4);
  auto* l = c.mutable_learner();
  l->set_rollout_steps(16);
  l->set_seq_len(8);
  l->set_epochs(2);
  l->set_minibatches(2);
  l->set_lstm_hidden(32);
  l->set_head_hidden(16);
  auto* e = c.mutable_env();
  e->set_max_steps(11);  // time limits inside a rollout: the two-phase exchange
  e->set_train_min_rows(12), e->set_train_max_rows(16);
  e->set_train_min_cols(12), e->set_train_max_cols(16);
  e->set_train_layout_pool(4);
  e->set_map_full_sync_every(5);
  ValidateConfig(c, "TinyConfig");
  return c;
}

// Plays the world process: the observation of each drone after every tick.
class WorldHarness {
 public:
  WorldHarness(const proto::Config& c, uint64_t seed)
      : envs_(c.topology().envs_per_world()),
        drones_(c.topology().drones_per_world()),
        floor_plan_(c.env().floor_plan()),
        world_(c.env(), envs_, drones_, seed, MakeTrainSource(c.env(), seed)) {
    world_.ResetAll();
    actions_.assign(size_t(envs_) * drones_, 0);
  }
  bus::ObservationMsg Obs(int d) const {
    bus::ObservationMsg m;
    m.drone_id = d;
    m.tick = tick_;
    for (int e = 0; e < envs_; ++e) m.reading.push_back(world_.Final(e, d));
    for (const EpisodeSummary& s : world_.finished())
      m.reset.push_back({s.env, world_.Current(s.env, d)});
    if (floor_plan_) StartingPlans(world_, tick_ == 0, &m.plan);  // as the world node
    return m;
  }
  void Step(const std::vector<bus::ActionMsg>& acts) {
    for (int d = 0; d < drones_; ++d)
      for (int e = 0; e < envs_; ++e) actions_[size_t(e) * drones_ + d] = acts[d].actions[e];
    world_.Step(actions_);
    ++tick_;
  }
  const VecWorld& world() const { return world_; }

 private:
  int envs_, drones_;
  bool floor_plan_;
  VecWorld world_;
  std::vector<int> actions_;
  int64_t tick_ = 0;
};

bool SameFloats(const float* a, const float* b, int64_t n) {
  return std::memcmp(a, b, size_t(n) * sizeof(float)) == 0;
}

// GIVEN one drone, the same world seed and the same rng seed on both sides
void ExpectOneDroneEqualsInProcessTrainer(const proto::Config& c) {
  const int B = c.topology().envs_per_world(), T = c.learner().rollout_steps();
  const int obs_dim = ObsDim(c);
  const uint64_t world_seed = 12345;
  // (in-process on 2 threads, as `uavloc train` on this machine; the agent
  // runs the same parallel parts one after another)
  ThreadPool pool(2);
  SwarmCollector collector(c, B, world_seed, &pool);
  Learner in_process(c, obs_dim), distributed(c, obs_dim);
  collector.ResetState(in_process.network().config());
  std::mt19937_64 rng(c.seed());
  Rollout rollout(T, B, c.learner().seq_len(), obs_dim, in_process.network().config());
  DroneAgent agent(c, 0, 0, 1, B, AgentMode::kTrain, c.seed(), 99);
  WorldHarness world(c, world_seed);
  ASSERT_TRUE(agent.SetWeights(
      {distributed.network().params(), size_t(distributed.network().num_params())}, 0, 0, 0));
  const auto& L = c.learner();
  std::vector<float> grad(size_t(in_process.network().num_params()));
  GradientScratch scratch;
  int64_t steps_a = 0, steps_b = 0;
  bus::GradientMsg g;
  std::vector<int> acted;  // the agent's actions of the rollout being collected
  for (int update = 0; update < 3; ++update) {
    // WHEN the in-process trainer runs one update (PpoTrainer::Update) ...
    const int64_t steps_before = steps_a;
    const nn::PpoHyper hyper = UpdateHyper(c, steps_a);
    CollectStats cs;
    steps_a += collector.Collect(in_process.network(), rng, &rollout, &cs);
    std::vector<float> grads_a;
    for (int k = 0; k < L.epochs() * L.minibatches(); ++k) {
      const nn::LossStats s = MinibatchGradient(in_process.network(), rollout, L, hyper, k, rng,
                                                &scratch, grad.data(), &pool);
      if (hyper.imitation_coef > 0) {  // the term is really there
        EXPECT_GT(s.n_labelled, 0) << "update " << update << " round " << k;
        EXPECT_GT(s.imitation_loss, 0) << "update " << update << " round " << k;
      }
      grads_a.insert(grads_a.end(), grad.begin(), grad.end());
      in_process.Apply(grad.data(), steps_a);
    }
    // ... and the agent collects the same T ticks and sends its rounds
    for (;;) {
      ASSERT_EQ(agent.BeginTick(world.Obs(0)), TickStatus::kOk);
      while (agent.exchanging()) agent.CompleteExchange();
      if (agent.rollout_ready()) break;
      const bus::ActionMsg& a = agent.Act();
      for (uint8_t x : a.actions) acted.push_back(x);
      world.Step({a});
    }
    // (the agent's update starts from the env steps of the weights it collected with)
    ASSERT_EQ(agent.update_env_steps(), steps_before) << "update " << update;
    steps_b += int64_t(T) * B;
    ASSERT_EQ(int(acted.size()), T * B) << "update " << update;
    for (int t = 0; t < T; ++t)
      for (int e = 0; e < B; ++e)
        ASSERT_EQ(acted[size_t(t) * B + e], rollout.action(t)[e])
            << "update " << update << " t " << t;
    for (int k = 0; k < agent.rounds_per_update(); ++k) {
      agent.ComputeGradient(k, &g);
      EXPECT_TRUE(
          SameFloats(g.grad.data(), grads_a.data() + size_t(k) * grad.size(), int64_t(grad.size())))
          << "update " << update << " round " << k;
      EXPECT_GE(g.samples, 1);
      distributed.Apply(g.grad.data(), steps_b);
      ASSERT_TRUE(agent.SetWeights({distributed.network().params(), grad.size()},
                                   distributed.version(), k + 1, steps_b));
    }
    agent.FinishUpdate();
    // THEN the weights agree bit for bit after every update
    EXPECT_TRUE(SameFloats(in_process.network().params(), distributed.network().params(),
                           in_process.network().num_params()))
        << "update " << update;
    acted.clear();
    const bus::ActionMsg& a = agent.Act();  // step 0 of the next rollout
    for (uint8_t x : a.actions) acted.push_back(x);
    world.Step({a});
  }
}

TEST(DroneAgent, OneDroneEqualsInProcessTrainerBitForBit) {
  ExpectOneDroneEqualsInProcessTrainer(TinyConfig(1));
}

// With the imitation term, decaying over the 3 updates (coefficients 1, 2/3,
// 1/3): the agent's coefficient, from the env steps its weights carry, is the
// trainer's, from its env-step counter.
TEST(DroneAgent, OneDroneWithImitationEqualsInProcessTrainerBitForBit) {
  proto::Config c = TinyConfig(1);
  c.mutable_env()->set_coverage_inputs(true);
  c.mutable_env()->set_belief_inputs(true);
  c.mutable_learner()->set_imitation_coef(1.f);
  c.mutable_learner()->set_imitation_env_steps(3 * 16 * 4);  // 3 updates of T x B
  ValidateConfig(c, "imitation");
  ASSERT_EQ(UpdateHyper(c, 0).imitation_coef, 1.f);
  ASSERT_FLOAT_EQ(UpdateHyper(c, 2 * 16 * 4).imitation_coef, 1.f / 3);  // update 2
  ExpectOneDroneEqualsInProcessTrainer(c);
}

// With a teacher that is no input (learner.imitation_teacher: the `rollout`
// searcher, kept small): each view computes the labels from its own replica,
// in the agent as in process, so the gradients still agree bit for bit and
// the term has labels (ExpectOneDroneEqualsInProcessTrainer checks both).
TEST(DroneAgent, OneDroneWithTheRolloutTeacherEqualsInProcessTrainerBitForBit) {
  proto::Config c = TinyConfig(1);
  c.mutable_env()->set_coverage_inputs(true);
  c.mutable_env()->set_belief_inputs(true);
  c.mutable_learner()->set_imitation_coef(1.f);
  c.mutable_learner()->set_imitation_env_steps(3 * 16 * 4);
  c.mutable_learner()->set_imitation_teacher("rollout");
  auto* r = c.mutable_env()->mutable_rollout();
  r->set_samples(2), r->set_horizon(6), r->set_sweep_horizon(8), r->set_wall_samples(1);
  ValidateConfig(c, "rollout teacher");
  ASSERT_TRUE(UpdateHyper(c, 0).teacher_labels);
  ExpectOneDroneEqualsInProcessTrainer(c);
  // Soft labels (learner.imitation_temperature): the agent's view prices the
  // moves as the in-process one does, so the gradients still agree.
  c.mutable_learner()->set_imitation_temperature(1.f);
  ValidateConfig(c, "soft rollout teacher");
  ASSERT_TRUE(UpdateHyper(c, 0).soft_teacher_targets);
  ExpectOneDroneEqualsInProcessTrainer(c);
}

// env.floor_plan over the wire: the world sends each env's walls with the
// episode's first reading (Observation.plan), and the agent's gradients equal
// the in-process trainer's, whose replicas start with the scenario's walls.
TEST(DroneAgent, OneDroneWithAFloorPlanEqualsInProcessTrainerBitForBit) {
  proto::Config c = TinyConfig(1);
  c.mutable_env()->set_coverage_inputs(true);
  c.mutable_env()->set_belief_inputs(true);  // belief's paths go round the known walls
  c.mutable_env()->set_floor_plan(true);
  ValidateConfig(c, "floor plan");
  ExpectOneDroneEqualsInProcessTrainer(c);
}

// An agent with env.floor_plan refuses, and leaves untouched, a tick that
// starts an episode without its walls (a world whose env.floor_plan is
// false); with them its replica knows every wall before a step is taken.
TEST(DroneAgent, WithAFloorPlanRefusesATickWithoutTheWalls) {
  proto::Config c = TinyConfig(1);
  c.mutable_env()->set_floor_plan(true);
  DroneAgent agent(c, 0, 0, 1, 4, AgentMode::kExecute, c.seed(), 99);
  WorldHarness world(c, 7);
  bus::ObservationMsg bare = world.Obs(0);
  ASSERT_EQ(bare.plan.size(), 4u);
  bare.plan.erase(bare.plan.begin() + 2);
  EXPECT_EQ(agent.BeginTick(bare), TickStatus::kNoPlan);
  EXPECT_NE(std::string(TickStatusName(TickStatus::kNoPlan)).find("env.floor_plan"),
            std::string::npos);
  ASSERT_EQ(agent.BeginTick(world.Obs(0)), TickStatus::kOk);
  while (agent.exchanging()) agent.CompleteExchange();
  for (int e = 0; e < 4; ++e) {
    const Grid& g = world.world().world(e).scenario().grid;
    for (int i = 0; i < g.size(); ++i)
      ASSERT_EQ(agent.view(e).replica().StateAt(i) == kObstacle, g.raw()[size_t(i)] != 0)
          << "env " << e << " cell " << i;
  }
}

// The replicas of the in-process DeltaExchange, fed the same world readings.
class ReferenceViews {
 public:
  ReferenceViews(const proto::Config& c, int envs, int drones) : drones_(drones) {
    views_.assign(size_t(envs) * drones, DroneView(c.env(), NeighbourInputs(c)));
    for (int e = 0; e < envs; ++e) exchange_.emplace_back(c.env(), drones);
  }
  void Start(const VecWorld& w) {
    for (int e = 0; e < w.envs(); ++e) StartEnv(w, e);
  }
  void Step(const VecWorld& w) {
    for (int e = 0; e < w.envs(); ++e) {
      for (int d = 0; d < drones_; ++d) View(e, d).OnStep(w.Final(e, d));
      if (!w.Final(e, 0).done) {
        exchange_[e].Exchange(w.world(e).step(), Env(e), rng_);
        continue;
      }
      if (w.Final(e, 0).truncated) exchange_[e].Exchange(w.Final(e, 0).step, Env(e), rng_);
      StartEnv(w, e);
    }
  }
  DroneView& View(int e, int d) { return views_[size_t(e) * drones_ + d]; }

 private:
  std::span<DroneView> Env(int e) {
    return std::span(views_).subspan(size_t(e) * drones_, drones_);
  }
  void StartEnv(const VecWorld& w, int e) {
    for (int d = 0; d < drones_; ++d) View(e, d).OnReset(w.Current(e, d), drones_, d);
    exchange_[e].Exchange(0, Env(e), rng_);
  }
  int drones_;
  std::vector<DroneView> views_;
  std::vector<DeltaExchange> exchange_;
  std::mt19937_64 rng_{1};
};

// N training agents of world 0 (seeds 100 + d), each on fresh weights.
std::vector<std::unique_ptr<DroneAgent>> TrainingAgents(const proto::Config& c, int B, int N) {
  std::vector<std::unique_ptr<DroneAgent>> agents;
  for (int d = 0; d < N; ++d) {
    agents.push_back(std::make_unique<DroneAgent>(c, 0, d, N, B, AgentMode::kTrain, 100 + d, d));
    Learner l(c, ObsDim(InputGroups{.neighbour = true}));
    agents[d]->SetWeights({l.network().params(), size_t(l.network().num_params())}, 0, 0, 0);
  }
  return agents;
}

// Ends a tick of the exchange tests, which do not train: every agent acts, the
// world steps and the reference views follow. Returns the envs it truncated.
int EndTick(std::vector<std::unique_ptr<DroneAgent>>& agents, WorldHarness& world,
            ReferenceViews& ref) {
  for (auto& a : agents)
    if (a->rollout_ready()) a->FinishUpdate();
  std::vector<bus::ActionMsg> acts;
  for (auto& a : agents) acts.push_back(a->Act());
  world.Step(acts);
  int truncations = 0;
  for (const EpisodeSummary& s : world.world().finished())
    truncations += world.world().Final(s.env, 0).truncated;
  ref.Step(world.world());
  return truncations;
}

TEST(DroneAgent, ReplicasMatchInProcessExchangeWithPeersAheadOrBehind) {
  // GIVEN two drones whose deltas reach each other early (before the peer's
  // own step of that tick) and envs that hit the time limit
  const proto::Config c = TinyConfig(2);
  const int B = c.topology().envs_per_world(), N = 2;
  WorldHarness world(c, 777);
  ReferenceViews ref(c, B, N);
  ref.Start(world.world());
  std::vector<std::unique_ptr<DroneAgent>> agents = TrainingAgents(c, B, N);
  const std::vector<uint8_t> wait = {1, 1};
  int truncations = 0, two_phase_ticks = 0;
  for (int tick = 0; tick < 60; ++tick) {
    // WHEN drone 1 runs ahead: its deltas are delivered before drone 0 begins
    ASSERT_EQ(agents[1]->BeginTick(world.Obs(1)), TickStatus::kOk);
    agents[0]->AddPeerDelta(agents[1]->outgoing());
    ASSERT_EQ(agents[0]->BeginTick(world.Obs(0)), TickStatus::kOk);
    agents[1]->AddPeerDelta(agents[0]->outgoing());
    int phases = 0;
    while (agents[0]->exchanging()) {
      ASSERT_TRUE(agents[1]->exchanging());
      ASSERT_TRUE(agents[0]->PeersReady(wait) && agents[1]->PeersReady(wait)) << "tick " << tick;
      agents[0]->CompleteExchange();
      agents[1]->CompleteExchange();
      ++phases;
      if (agents[0]->exchanging()) {
        agents[1]->AddPeerDelta(agents[0]->outgoing());
        agents[0]->AddPeerDelta(agents[1]->outgoing());
      }
    }
    two_phase_ticks += phases == 2;
    // THEN every replica and observation equals the in-process one
    for (int e = 0; e < B; ++e) {
      for (int d = 0; d < N; ++d) {
        const MapReplica& got = agents[d]->view(e).replica();
        ASSERT_TRUE(got.SameContents(ref.View(e, d).replica()))
            << "tick " << tick << " env " << e << " drone " << d;
        std::vector<float> want(size_t(ObsDim(InputGroups{.neighbour = true})));
        // An env that just ended observes the first reading of its next episode.
        const SensorReading& r = world.world().Final(e, d).done ? world.world().Current(e, d)
                                                                : world.world().Final(e, d);
        ref.View(e, d).Observe(r, want);
        ASSERT_TRUE(SameFloats(agents[d]->observation(e), want.data(), int64_t(want.size())))
            << "tick " << tick << " env " << e << " drone " << d;
        // AND it knows where its active peer is after the step it decides on
        // (what env.mask_peer_moves needs: agent/mask/drone_mask.h)
        const int p = 1 - d;
        const SensorReading& rp = world.world().Final(e, 0).done ? world.world().Current(e, p)
                                                                 : world.world().Final(e, p);
        Cell at;
        if (rp.active) {
          ASSERT_TRUE(got.PositionAt(p, r.step, &at)) << "tick " << tick << " env " << e;
          EXPECT_EQ(at, rp.position) << "tick " << tick << " env " << e;
        }
      }
    }
    truncations += EndTick(agents, world, ref);
  }
  EXPECT_GT(truncations, 0);
  EXPECT_GT(two_phase_ticks, 0);
}

TEST(DroneAgent, LimitedLinksAndRelaysMatchInProcessExchangeWithPeersInReverseOrder) {
  // GIVEN four drones that hear each other within 5 cells (env.links), relaying,
  // with shared readings, and envs that hit the time limit
  proto::Config c = TinyConfig(4);
  c.mutable_env()->set_share_readings(true);
  c.mutable_env()->mutable_links()->set_enabled(true);
  c.mutable_env()->mutable_links()->set_range_cells(5);
  c.mutable_env()->mutable_links()->set_relay_bytes(30);  // one cell a tick: the order counts
  ValidateConfig(c, "links");
  const int B = c.topology().envs_per_world(), N = 4;
  WorldHarness world(c, 2828);
  ReferenceViews ref(c, B, N);
  ref.Start(world.world());
  std::vector<std::unique_ptr<DroneAgent>> agents = TrainingAgents(c, B, N);
  // Every agent's outgoing deltas to every other, the senders in reverse order.
  auto deliver = [&] {
    for (int from = N - 1; from >= 0; --from)
      for (int to = 0; to < N; ++to)
        if (to != from) agents[size_t(to)]->AddPeerDelta(agents[size_t(from)]->outgoing());
  };
  int truncations = 0, relayed = 0, unheard = 0;
  for (int tick = 0; tick < 60; ++tick) {
    // WHEN every peer's delta reaches every agent (the world's links decide
    // which it merges), in another order than the in-process exchange's
    for (int d = 0; d < N; ++d) ASSERT_EQ(agents[d]->BeginTick(world.Obs(d)), TickStatus::kOk);
    deliver();
    while (agents[0]->exchanging()) {
      for (auto& a : agents) a->CompleteExchange();
      if (agents[0]->exchanging()) deliver();
    }
    for (auto& a : agents)
      for (const bus::EnvMapDelta& d : a->outgoing().env) relayed += !d.delta.relay.empty();
    // THEN every replica equals the in-process one
    for (int e = 0; e < B; ++e) {
      for (int d = 0; d < N; ++d) {
        ASSERT_TRUE(agents[d]->view(e).replica().SameContents(ref.View(e, d).replica()))
            << "tick " << tick << " env " << e << " drone " << d;
        for (int p = 0; p < N; ++p) unheard += p != d && !agents[d]->view(e).Hears(p);
      }
    }
    truncations += EndTick(agents, world, ref);
  }
  // AND the run had what it is about: time limits, links down, relayed segments
  EXPECT_GT(truncations, 0);
  EXPECT_GT(unheard, 0);
  EXPECT_GT(relayed, 0);
}

TEST(DroneAgent, RefusesWrongInputWithoutThrowing) {
  const proto::Config c = TinyConfig(2);
  DroneAgent agent(c, 3, 1, 2, 4, AgentMode::kExecute, 1, 1);
  WorldHarness world(c, 5);
  bus::ObservationMsg obs = world.Obs(1);
  obs.world_id = 3;
  struct Case {
    const char* what;
    bus::ObservationMsg msg;
    TickStatus want;
  };
  bus::ObservationMsg other_drone = obs, other_world = obs, short_msg = obs;
  other_drone.drone_id = 0;
  other_world.world_id = 2;
  short_msg.reading.pop_back();
  // GIVEN observations for someone else or of the wrong shape
  for (const Case& k : std::vector<Case>{{"other drone", other_drone, TickStatus::kNotMine},
                                         {"other world", other_world, TickStatus::kNotMine},
                                         {"B differs", short_msg, TickStatus::kBadShape}}) {
    // WHEN the agent is handed one THEN it refuses it and stays usable
    EXPECT_EQ(agent.BeginTick(k.msg), k.want) << k.what;
  }
  ASSERT_EQ(agent.BeginTick(obs), TickStatus::kOk);
  EXPECT_EQ(agent.BeginTick(obs), TickStatus::kBusy) << "tick not finished";
  while (agent.exchanging()) agent.CompleteExchange();
  agent.Act();
  EXPECT_EQ(agent.BeginTick(obs), TickStatus::kDuplicate);
  bus::ObservationMsg future = obs;
  future.tick = obs.tick + 5;
  EXPECT_EQ(agent.BeginTick(future), TickStatus::kWrongTick) << "a gap needs allow_gap";
  // Peer deltas: own echo, another world and an unknown drone are ignored.
  bus::MapDeltaMsg d;
  d.world_id = 3;
  d.drone_id = 1;
  EXPECT_FALSE(agent.AddPeerDelta(d)) << "own echo";
  d.drone_id = 7;
  EXPECT_FALSE(agent.AddPeerDelta(d)) << "unknown drone";
  d.drone_id = 0;
  d.world_id = 4;
  EXPECT_FALSE(agent.AddPeerDelta(d)) << "other world";
  d.world_id = 3;
  EXPECT_TRUE(agent.AddPeerDelta(d));
}

TEST(DroneAgent, PeerPhasesFollowMessageOrderWithinATick) {
  // GIVEN an agent in tick 0 waiting for its peer
  const proto::Config c = TinyConfig(2);
  DroneAgent agent(c, 0, 0, 2, 4, AgentMode::kExecute, 1, 1);
  WorldHarness world(c, 5);
  ASSERT_EQ(agent.BeginTick(world.Obs(0)), TickStatus::kOk);
  EXPECT_FALSE(agent.PeerReady(1));
  bus::MapDeltaMsg d;
  d.drone_id = 1;
  d.tick = 0;
  // WHEN the peer's first message of the tick arrives THEN phase 0 is ready
  agent.AddPeerDelta(d);
  EXPECT_TRUE(agent.PeerReady(1));
  EXPECT_TRUE(agent.PeersReady(std::vector<uint8_t>{0, 0})) << "nobody to wait for";
  // AND a dead peer (not waited for) never blocks
  EXPECT_TRUE(agent.PeersReady(std::vector<uint8_t>{1, 0}));
}

TEST(DroneAgent, LateJoinerStartsEnvsAtResetAndCollectsAlignedRollouts) {
  // GIVEN an agent whose first observation is tick 3 (it missed 0..2)
  const proto::Config c = TinyConfig(1);
  const int B = c.topology().envs_per_world(), T = c.learner().rollout_steps();
  DroneAgent agent(c, 0, 0, 1, B, AgentMode::kTrain, 1, 1);
  Learner l(c, ObsDim(InputGroups{}));
  agent.SetWeights({l.network().params(), size_t(l.network().num_params())}, 0, 0, 0);
  WorldHarness world(c, 9);
  for (int t = 0; t < 3; ++t) {
    bus::ActionMsg a;
    a.actions.assign(size_t(B), uint8_t(t % 8));
    world.Step({a});
  }
  // WHEN it is not allowed to join late THEN tick 3 is a wrong tick
  EXPECT_EQ(agent.BeginTick(world.Obs(0)), TickStatus::kWrongTick);
  // WHEN it joins and acts THEN it does not record until a tick multiple of T
  for (int t = 3; t <= T; ++t) {
    ASSERT_EQ(agent.BeginTick(world.Obs(0), /*allow_gap=*/t == 3), TickStatus::kOk) << t;
    while (agent.exchanging()) agent.CompleteExchange();
    ASSERT_FALSE(agent.rollout_ready());
    const bus::ActionMsg& a = agent.Act();
    EXPECT_EQ(agent.collecting(), t == T) << t;
    world.Step({a});
  }
}

}  // namespace
}  // namespace uavloc
