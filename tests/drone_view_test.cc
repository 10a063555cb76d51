// Reward and observation of one drone (agent/view/drone_view.h, DESIGN §2 table).
#include "agent/view/drone_view.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "agent/search/baselines.h"
#include "agent/learned/delta_exchange.h"
#include "tests/drone_view_fixtures.h"
#include "common/map/map_io.h"
#include "world/world.h"

namespace uavloc {
namespace {

// A reading on a 5x5 map at `pos`, flying, nothing around.
SensorReading At(Cell pos, float signal = 0.f) {
  SensorReading r;
  r.position = pos;
  r.signal = signal;
  r.map_rows = 5;
  r.map_cols = 5;
  r.step = 1;
  return r;
}

// Drone 1's visits reaching drone 0's view the way they do in a swarm: as a
// full-state MapDelta from drone 1's own replica of the rows x cols map.
void MergePeerVisits(DroneView& v, int rows, int cols, std::initializer_list<Cell> visits) {
  MapReplica peer;
  peer.Reset(rows, cols, 2, 1, 0);
  for (const Cell c : visits) peer.RecordVisit(c);
  MapDelta d;
  peer.TakeDelta(&d, true);
  ASSERT_TRUE(v.replica().Merge(d));
}

TEST(DroneView, RewardTable) {
  const proto::EnvConfig env;  // DESIGN §2 defaults
  struct Case {
    const char* row;
    int prior_visits;  // visits of the destination before the move
    float signal;
    int neighbours;  // quadrant flags set (from NE on)
    bool crashed, out, success, localized, truncated;
    float reward;
  };
  const Case cases[] = {
      {"state 0, no signal: +2", 0, 0.f, 0, false, false, false, false, false, 2.f},
      {"state 0: +2 + 250 s", 0, 0.5f, 0, false, false, false, false, false, 2.f + 125.f},
      {"state 2 (visited once): 0", 1, 0.5f, 0, false, false, false, false, false, 0.f},
      {"state 3 (twice): -1", 2, 0.5f, 0, false, false, false, false, false, -1.f},
      {"state 4 (three times): -4", 3, 0.f, 0, false, false, false, false, false, -4.f},
      {"state 4 (many): -4", 7, 0.f, 0, false, false, false, false, false, -4.f},
      {"crash: -50 only", 0, 0.9f, 1, true, true, false, false, false, -50.f},
      {"already out: 0", 0, 0.9f, 0, false, true, false, false, false, 0.f},
      {"neighbour: -2", 0, 0.f, 1, false, false, false, false, false, 0.f},
      {"two neighbours: -2 once", 2, 0.f, 2, false, false, false, false, false, -3.f},
      {"finder: exactly +1000", 0, 0.8f, 1, false, false, true, true, false, 1000.f},
      {"other drone on success: step + 1000", 0, 0.2f, 0, false, false, true, false, false,
       2.f + 50.f + 1000.f},
      {"other drone revisiting on success", 3, 0.f, 1, false, false, true, false, false,
       -4.f - 2.f + 1000.f},
      {"truncated: the step reward", 1, 0.f, 0, false, false, false, false, true, 0.f},
  };
  const Cell c{2, 2};
  for (const Case& k : cases) {
    // GIVEN the destination visited `prior_visits` times in the replica
    DroneView v(env, true);
    v.OnReset(At({0, 0}), 2, 0);
    for (int i = 0; i < k.prior_visits; ++i) v.replica().RecordVisit(c);
    SensorReading r = At(c, k.signal);
    for (int q = 0; q < k.neighbours; ++q) r.neighbour[size_t(q)] = 1;
    r.crashed = k.crashed;
    r.active = !k.out;
    r.success = k.success;
    r.localized = k.localized;
    r.truncated = k.truncated;
    r.done = k.success || k.truncated || k.out;
    // WHEN the step's reading arrives THEN the reward is the table's
    EXPECT_FLOAT_EQ(v.OnStep(r), k.reward) << k.row;
    // and a flying drone's visit is recorded after the reward, an out one's not
    EXPECT_EQ(v.replica().TotalVisits(c), k.prior_visits + (k.out ? 0 : 1)) << k.row;
  }
}

TEST(DroneView, RevisitsPayLessEachTime) {
  DroneView v(proto::EnvConfig{}, false);
  v.OnReset(At({2, 2}), 1, 0);  // the start counts as one visit
  const float expect[] = {0.f, -1.f, -4.f, -4.f};
  for (float e : expect) EXPECT_FLOAT_EQ(v.OnStep(At({2, 2}, 0.4f)), e);
  EXPECT_FLOAT_EQ(v.OnStep(At({2, 3}, 0.4f)), 2.f + 100.f);
}

TEST(DroneView, ObservationSlots) {
  // GIVEN a world where drone 0 at (1,1) has a wall N of it, drone 1 two cells E
  Scenario s;
  s.name = s.layout = "obs";
  s.grid = ParseLayoutRows({"#####", ".....", ".#...", ".....", "....."}, "obs");
  s.target = {1, 4};
  s.starts = {{1, 1}, {1, 3}};
  World w(proto::EnvConfig{});
  w.Reset(s, 2, 0);
  DroneView v(proto::EnvConfig{}, true);
  const SensorReading& r = w.readings()[0];
  v.OnReset(r, 2, 0);
  // drone 1's visits arrive through the shared map: (1,2) twice, (2,2) three times
  ASSERT_NO_FATAL_FAILURE(MergePeerVisits(v, 5, 5, {{1, 2}, {1, 2}, {2, 2}, {2, 2}, {2, 2}}));
  std::vector<float> obs(21, -9.f);
  v.Observe(r, obs);
  // THEN: obstacles N NE E SE S SW W NW; states / 4 in the same order; signal; quadrants
  const float q = 0.25f;
  const float expect[21] = {1,
                            1,
                            0,
                            0,
                            1,
                            0,
                            0,
                            1,  // N, NE, NW are wall; S (2,1) is '#'
                            1 * q,
                            1 * q,
                            3 * q,
                            4 * q,
                            1 * q,
                            0,
                            0,
                            1 * q,                   // E (1,2) visited twice, SE (2,2) 3x
                            float(1.0 - 3.0 / 6.0),  // d = 3 to (1,4)
                            0,
                            0,
                            0,
                            1};  // drone 1 at dx = 2, dy = 0: SE
  for (int i = 0; i < 21; ++i) EXPECT_FLOAT_EQ(obs[size_t(i)], expect[i]) << "slot " << i;
  // Without neighbour inputs only the first 17 slots are written.
  DroneView solo(proto::EnvConfig{}, false);
  solo.OnReset(r, 2, 0);
  std::vector<float> o17(21, -9.f);
  solo.Observe(r, o17);
  EXPECT_EQ(solo.obs_dim(), 17);
  EXPECT_FLOAT_EQ(o17[16], expect[16]);
  EXPECT_FLOAT_EQ(o17[17], -9.f);
  EXPECT_FLOAT_EQ(o17[10], 0.f);  // E: unknown in its own replica
}

// Coverage inputs on a 1 x 9 corridor, weak radius 2: a visit at column v rules
// out columns v-2 .. v+2; input E is the 1/d-weighted share of columns 1..8
// (d = column) still open.
TEST(DroneView, CoverageInputsShareOfOpenMapPerDirection) {
  proto::EnvConfig env;
  env.set_coverage_inputs(true);
  env.mutable_signal()->set_weak_radius(2.f);
  SensorReading r = At({0, 0});
  r.map_rows = 1;
  r.map_cols = 9;
  DroneView v(env, false);
  ASSERT_EQ(v.obs_dim(), 25);
  v.OnReset(r, 2, 0);
  std::vector<float> obs(25, -9.f);
  v.Observe(r, obs);
  float all = 0, open = 0;
  for (int d = 1; d <= 8; ++d) all += 1.f / float(d);
  for (int d = 3; d <= 8; ++d) open += 1.f / float(d);
  const int kE = 2;
  for (int k = 0; k < 8; ++k) {
    // THEN only E has cells; its share is columns 3..8 (own visit rules out 0..2)
    EXPECT_FLOAT_EQ(obs[size_t(17 + k)], k == kE ? open / all : 0.f) << kMoveName[size_t(k)];
  }
  // WHEN a peer's visit to column 6 arrives (rules out 4..8), only column 3
  // stays open; once the drone senses an obstacle there, nothing does
  ASSERT_NO_FATAL_FAILURE(MergePeerVisits(v, 1, 9, {{0, 6}}));
  v.Observe(r, obs);
  const float open_col3 = 1.f / 3.f;
  EXPECT_FLOAT_EQ(obs[17 + kE], open_col3 / all);
  std::array<uint8_t, kNumActions> wall{};
  wall[size_t(kE)] = 1;
  v.replica().RecordSensing({0, 2}, wall);  // obstacle at (0, 3)
  v.Observe(r, obs);
  EXPECT_FLOAT_EQ(obs[17 + kE], 0.f);
}

// With neighbour inputs too: coverage in [17, 25), quadrant flags in [25, 29).
TEST(DroneView, CoverageThenQuadrantFlags) {
  proto::EnvConfig env;
  env.set_coverage_inputs(true);
  EXPECT_EQ(ObsDim(InputGroups{.neighbour = true, .coverage = true}), 29);
  DroneView v(env, true);
  ASSERT_EQ(v.obs_dim(), 29);
  SensorReading r = At({2, 2});
  r.neighbour = {0, 1, 0, 1};
  v.OnReset(r, 2, 0);
  std::vector<float> obs(29, -9.f);
  v.Observe(r, obs);
  // 5 x 5, weak radius 6: the start visit rules out every cell
  for (int k = 17; k < 25; ++k) EXPECT_FLOAT_EQ(obs[size_t(k)], 0.f) << "slot " << k;
  EXPECT_FLOAT_EQ(obs[25], 0.f);
  EXPECT_FLOAT_EQ(obs[26], 1.f);
  EXPECT_FLOAT_EQ(obs[27], 0.f);
  EXPECT_FLOAT_EQ(obs[28], 1.f);
  // The explicit flag overrides env.coverage_inputs.
  DroneView plain(env, InputGroups{});
  EXPECT_EQ(plain.obs_dim(), 17);
  EXPECT_FALSE(plain.coverage_inputs());
}

// An offset counts for the nearest of the 8 directions: (-3, +1) is N (18.4°
// off), (-3, +2) is NE (11.3° off).
TEST(DroneView, CoverageSectorsAreNearestDirection) {
  proto::EnvConfig env;
  env.set_coverage_inputs(true);
  env.mutable_signal()->set_weak_radius(0.5f);  // a visit rules out its own cell only
  SensorReading r = At({3, 3});
  r.map_rows = 7;
  r.map_cols = 7;
  for (const Cell peer_visit : {Cell{0, 4}, Cell{0, 5}}) {
    DroneView v(env, false);
    v.OnReset(r, 2, 0);
    ASSERT_NO_FATAL_FAILURE(MergePeerVisits(v, 7, 7, {peer_visit}));
    std::vector<float> obs(25, -9.f);
    v.Observe(r, obs);
    const int hit = peer_visit.col == 4 ? 0 : 1;  // N or NE
    for (int k = 0; k < 8; ++k) {
      if (k == hit) EXPECT_LT(obs[size_t(17 + k)], 1.f) << kMoveName[size_t(k)];
      else EXPECT_FLOAT_EQ(obs[size_t(17 + k)], 1.f) << kMoveName[size_t(k)];
    }
  }
}

// The belief inputs are the one-hot move of the env.input_searcher (`belief`,
// or `bayes` under the radio model) that sees the same readings and replica:
// flying by them is flying the searcher — also in a copied view (evaluation
// copies one per drone).
TEST(DroneView, BeliefInputsAreTheSearchersMove) {
  for (const std::string searcher : {"belief", "bayes"}) {
    proto::EnvConfig env = BeliefInputsEnv();
    env.set_input_searcher(searcher);
    if (searcher == "bayes") env.mutable_radio()->set_enabled(true);
    const Scenario s = TwoRooms();
    World w(env);
    w.Reset(s, 1, 0);
    const std::vector<DroneView> views(1, DroneView(env, false));
    DroneView v = views[0];
    ASSERT_EQ(v.obs_dim(), 33);
    const std::unique_ptr<Policy> policy = MakeBaselinePolicy(searcher, env, 0);
    v.OnReset(w.readings()[0], 1, 0);
    std::vector<float> obs(33);
    for (bool start = true; !w.done(); start = false) {
      const SensorReading& r = w.readings()[0];
      if (!start) v.OnStep(r);
      v.Observe(r, obs);
      DroneContext ctx{&r, &v.replica(), obs, start, nullptr, {}, {}};
      int want = -1;
      policy->Act(1, 1, std::span(&ctx, 1), std::span(&want, 1));
      const std::vector<float> hint(obs.begin() + 25, obs.end());
      ASSERT_EQ(std::count(hint.begin(), hint.end(), 1.f), 1) << searcher << " step " << w.step();
      ASSERT_EQ(hint[size_t(want)], 1.f) << searcher << " step " << w.step();
      w.Step(std::span(&want, 1));
    }
    EXPECT_TRUE(w.success()) << searcher;
    EXPECT_LT(w.step(), 150) << searcher;
    // Once the episode is over the drone decides nothing: all 0.
    v.OnStep(w.readings()[0]);
    v.Observe(w.readings()[0], obs);
    EXPECT_EQ(std::count(obs.begin() + 25, obs.end(), 0.f), 8) << searcher;
  }
}

// BeliefObsOffset (where the imitation loss reads its teacher's move) is
// where Observe writes the searcher's one-hot, with and without the
// neighbour flags that follow the optional groups.
TEST(DroneView, BeliefObsOffsetIsWhereObserveWritesThem) {
  EXPECT_EQ(BeliefObsOffset({true, true, false}), -1);
  const proto::EnvConfig env = BeliefInputsEnv();
  for (const bool neighbour : {false, true}) {
    World w(env);
    w.Reset(TwoRooms(), 1, 0);
    DroneView v(env, neighbour);
    v.OnReset(w.readings()[0], 1, 0);
    std::vector<float> obs(size_t(v.obs_dim()));
    const SensorReading& r = w.readings()[0];
    v.Observe(r, obs);
    const std::unique_ptr<Policy> policy = MakeBaselinePolicy("belief", env, 0);
    DroneContext ctx{&r, &v.replica(), obs, true, nullptr, {}, {}};
    int want = -1;
    policy->Act(1, 1, std::span(&ctx, 1), std::span(&want, 1));
    const int off = BeliefObsOffset({neighbour, true, true});
    ASSERT_LE(off + kBeliefObsDim, v.obs_dim()) << neighbour;
    const auto slice = std::span(obs).subspan(size_t(off), kBeliefObsDim);
    EXPECT_EQ(std::count(slice.begin(), slice.end(), 1.f), 1) << neighbour;
    EXPECT_EQ(slice[size_t(want)], 1.f) << "neighbour " << neighbour << " move " << want;
  }
}

// env.share_readings: a peer's readings reach this drone's searcher through
// the replica, exactly as if they were handed to it (and not without the option).
TEST(DroneView, SharedReadingsReachTheSearcher) {
  Scenario s = TwoRooms();
  s.starts = {{1, 1}, {10, 10}};  // drone 1 reads 1 - 4/6 of the target at (10, 14)
  std::vector<int> wants;  // drone 0's move without, then with sharing
  for (const bool share : {false, true}) {
    proto::EnvConfig env = BeliefInputsEnv();
    env.set_share_readings(share);
    World w(env);
    w.Reset(s, 2, 0);
    const SensorReading& mine = w.readings()[0];
    const SensorReading& theirs = w.readings()[1];
    ASSERT_GT(theirs.signal, 0.f);
    ASSERT_FALSE(theirs.localized);
    DroneView v0(env, true), v1(env, true);
    v0.OnReset(mine, 2, 0);
    v1.OnReset(theirs, 2, 1);
    MapDelta d;
    v1.replica().TakeDelta(&d, true);
    EXPECT_EQ(d.signal_sum.empty(), !share);
    ASSERT_TRUE(v0.replica().Merge(d));
    std::vector<float> obs(size_t(v0.obs_dim()));
    v0.Observe(mine, obs);
    const std::vector<float> hint(obs.begin() + 25, obs.begin() + 33);
    // The reference: a `belief` searcher for drone 0 alone, given drone 1's
    // reading (with sharing) or nothing more (without).
    const std::unique_ptr<Policy> ref = MakeBaselinePolicy("belief", env, 0);
    std::vector<float> ref_obs(obs.size());
    SensorReading peer = theirs;
    peer.obstacle.fill(0);
    DroneContext ctx{&mine, &v0.replica(), ref_obs, true, nullptr, {}, {}};
    if (share) ctx.peer_readings = std::span(&peer, 1);
    int want = -1;
    ref->Act(1, 1, std::span(&ctx, 1), std::span(&want, 1));
    ASSERT_GE(want, 0);
    EXPECT_EQ(hint[size_t(want)], 1.f) << "share " << share;
    wants.push_back(want);
  }
  // The peer's reading changes the decision: the searcher now heads for the
  // ring it puts the target on, instead of sweeping for a first signal.
  EXPECT_NE(wants[0], wants[1]);
}

// env.input_searcher_joint: each drone plans the whole swarm on its own
// replica, the peers placed where their MapDeltas put them, and its input is
// its own move of that plan — so a swarm flying by its inputs flies exactly as
// the central `belief` deciding for all of them at once. Without the option a
// drone plans alone, and the two part ways (goals are no longer claimed).
TEST(DroneView, JointInputsAreTheCentralSearchersMoves) {
  Scenario s = TwoRooms();
  s.starts = {{1, 1}, {1, 3}, {3, 1}};
  const int n = 3;
  for (const bool joint : {true, false}) {
    proto::EnvConfig env = BeliefInputsEnv();
    env.set_share_readings(true);
    env.set_input_searcher_joint(joint);
    World w(env);
    w.Reset(s, n, 0);
    std::vector<DroneView> views(size_t(n), DroneView(env, true));
    for (int d = 0; d < n; ++d) views[size_t(d)].OnReset(w.readings()[size_t(d)], n, d);
    DeltaExchange exchange(env, n);
    std::mt19937_64 rng(1);
    exchange.Exchange(0, views, rng);
    const std::unique_ptr<Policy> central = MakeBaselinePolicy("belief", env, 0);
    std::vector<std::vector<float>> obs(size_t(n), std::vector<float>(37));
    int differ = 0;
    for (bool start = true; !w.done(); start = false) {
      if (!start) {
        for (int d = 0; d < n; ++d) views[size_t(d)].OnStep(w.readings()[size_t(d)]);
        exchange.Exchange(w.step(), views, rng);
      }
      std::vector<DroneContext> ctx(static_cast<size_t>(n));
      std::vector<int> want(static_cast<size_t>(n), -1), hinted(static_cast<size_t>(n), 0);
      for (int d = 0; d < n; ++d) {
        views[size_t(d)].Observe(w.readings()[size_t(d)], obs[size_t(d)]);
        ctx[size_t(d)] = DroneContext{&w.readings()[size_t(d)], &views[size_t(d)].replica(),
                                      obs[size_t(d)], start, nullptr, {}, {}};
        const auto hint = std::span(obs[size_t(d)]).subspan(25, kBeliefObsDim);
        hinted[size_t(d)] = int(std::find(hint.begin(), hint.end(), 1.f) - hint.begin());
      }
      central->Act(1, n, ctx, want);
      for (int d = 0; d < n; ++d) {
        if (!Decides(ctx[size_t(d)])) continue;
        differ += hinted[size_t(d)] != want[size_t(d)];
        if (joint) {
          ASSERT_EQ(hinted[size_t(d)], want[size_t(d)]) << "drone " << d << " step " << w.step();
        }
      }
      w.Step(joint ? std::span<const int>(hinted) : std::span<const int>(want));
    }
    EXPECT_TRUE(w.success()) << "joint " << joint;
    if (!joint) {
      EXPECT_GT(differ, 0) << "planning alone should part from the central plan";
    }
  }
}

// A copied view starts its own searcher: after a reset it gives the same
// inputs as the original; copied mid-episode it restarts from the next
// reading instead of planning on an empty belief.
TEST(DroneView, BeliefInputsSurviveCopies) {
  const proto::EnvConfig env = BeliefInputsEnv();
  const Scenario s = TwoRooms();
  World w(env);
  w.Reset(s, 1, 0);
  DroneView a(env, true);
  ASSERT_EQ(a.obs_dim(), 37);
  a.OnReset(w.readings()[0], 1, 0);
  std::vector<std::vector<float>> obs(3, std::vector<float>(37));
  a.Observe(w.readings()[0], obs[0]);
  DroneView b = a;
  std::vector<DroneView> views(2, a);
  b.OnReset(w.readings()[0], 1, 0);
  b.Observe(w.readings()[0], obs[1]);
  EXPECT_EQ(obs[0], obs[1]);
  views[1] = b;
  views[1].OnReset(w.readings()[0], 1, 0);
  views[1].Observe(w.readings()[0], obs[2]);
  EXPECT_EQ(obs[0], obs[2]);
  EXPECT_EQ(std::count(obs[2].begin() + 25, obs[2].begin() + 33, 1.f), 1);
  views[0].Observe(w.readings()[0], obs[2]);  // copied after a's Observe, never reset
  EXPECT_EQ(obs[0], obs[2]);
}

// Belief inputs without coverage inputs are refused.
TEST(DroneView, BeliefInputsNeedCoverageInputs) {
  proto::EnvConfig env;
  env.set_belief_inputs(true);
  EXPECT_THROW(DroneView(env, false), std::invalid_argument);
}

// Every width an observation can have maps back to its input groups; others
// are refused with the list of allowed widths.
TEST(DroneView, InputGroupsOfWidth) {
  EXPECT_EQ(InputGroupsOfWidth(17), (InputGroups{false, false, false}));
  EXPECT_EQ(InputGroupsOfWidth(21), (InputGroups{true, false, false}));
  EXPECT_EQ(InputGroupsOfWidth(25), (InputGroups{false, true, false}));
  EXPECT_EQ(InputGroupsOfWidth(29), (InputGroups{true, true, false}));
  EXPECT_EQ(InputGroupsOfWidth(33), (InputGroups{false, true, true}));
  EXPECT_EQ(InputGroupsOfWidth(37), (InputGroups{true, true, true}));
  EXPECT_EQ(InputGroupsOfWidth(41), (InputGroups{false, true, true, true}));
  EXPECT_EQ(InputGroupsOfWidth(45), (InputGroups{true, true, true, true}));
  EXPECT_THROW(InputGroupsOfWidth(18), std::invalid_argument);
  try {
    InputGroupsOfWidth(18);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "a policy with 18 inputs: no observation has that width (allowed: 17, 21, 25, "
                 "29, 33, 37, 41, 45, 49, 53, 57, 61, 700, 704, 708, 712, 716, 720, 724, 728, 732, "
                 "736)");
  }
}

TEST(DroneView, ResetCountsStartAndSensing) {
  Scenario s;
  s.name = s.layout = "r";
  s.grid = ParseLayoutRows({"...", ".#.", "..."}, "r");
  s.target = {2, 2};
  s.starts = {{0, 0}};
  World w(proto::EnvConfig{});
  w.Reset(s, 1, 4);
  DroneView v(proto::EnvConfig{}, false);
  v.OnReset(w.readings()[0], 1, 0);
  EXPECT_EQ(v.replica().State({0, 0}), kVisited1);
  EXPECT_EQ(v.replica().State({1, 1}), kObstacle);
  EXPECT_EQ(v.replica().State({0, 1}), kUnknown);
  EXPECT_EQ(v.replica().episode(), 4);
  EXPECT_EQ(v.replica().rows(), 3);
}

}  // namespace
}  // namespace uavloc
