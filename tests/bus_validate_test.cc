// Validate() of every bus message (validate.h) and the keep-last queue of the
// in-process backend: the receiver's defences, without any bus.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "common/bus/keep_last_queue.h"
#include "common/bus/validate.h"
#include "tests/bus_test_util.h"

namespace uavloc::bus {
namespace {

template <class T>
struct Case {
  const char* name;
  std::function<void(T*)> spoil;
  const char* field;  // must appear in the reason
};

template <class T>
void ExpectAllRejected(const T& good, const std::vector<Case<T>>& cases) {
  std::string why;
  ASSERT_TRUE(Validate(good, &why)) << why;
  for (const Case<T>& c : cases) {
    T bad = good;
    c.spoil(&bad);
    why.clear();
    EXPECT_FALSE(Validate(bad, &why)) << c.name;
    EXPECT_NE(why.find(c.field), std::string::npos) << c.name << ": " << why;
    EXPECT_FALSE(Validate(bad, nullptr)) << c.name;
  }
}

const float kNan = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

TEST(BusValidate, ObservationRejectsEveryInconsistency) {
  ExpectAllRejected<ObservationMsg>(
      testing::Observation(3, 2, 10, 4),
      {
          {"world id", [](auto* m) { m->world_id = -1; }, "world_id"},
          {"drone id", [](auto* m) { m->drone_id = 255; }, "drone_id"},
          {"tick", [](auto* m) { m->tick = -5; }, "tick"},
          {"incarnation", [](auto* m) { m->incarnation = -1; }, "incarnation"},
          {"no envs", [](auto* m) { m->reading.clear(); }, "reading"},
          {"too many envs", [](auto* m) { m->reading.resize(5000, m->reading[0]); }, "reading"},
          {"inf signal", [](auto* m) { m->reading[2].signal = kInf; }, "reading[2].signal"},
          {"signal > 1", [](auto* m) { m->reading[0].signal = 1.5f; }, "signal"},
          {"map too big", [](auto* m) { m->reading[0].map_rows = 2000; }, "map_rows"},
          {"active off map", [](auto* m) { m->reading[0].position.col = 30; }, "col"},
          {"flag 2", [](auto* m) { m->reading[3].neighbour[1] = 2; }, "neighbour"},
          {"drone flag 2", [](auto* m) { m->reading[3].drone[1] = 2; }, "reading[3].drone"},
          {"crashed but active", [](auto* m) { m->reading[0].crashed = true; }, "crashed"},
          {"success not done", [](auto* m) { m->reading[0].success = true; }, "done"},
          {"negative step", [](auto* m) { m->reading[0].step = -1; }, "step"},
          {"reset count", [](auto* m) { m->reset.push_back(m->reset[0]); }, "reset"},
          {"reset env", [](auto* m) { m->reset[0].env = 9; }, "reset[0].env"},
          {"reset not fresh", [](auto* m) { m->reset[0].reading.step = 4; }, "reset[0]"},
          {"reset old episode", [](auto* m) { m->reset[0].reading.episode = 7; }, "reset[0]"},
          {"reset reading bad", [](auto* m) { m->reset[0].reading.signal = kNan; },
           "reset[0].reading.signal"},
          {"hears itself", [](auto* m) { m->reading[1].heard |= 1u << 2; }, "reading[1].heard"},
          {"reset hears itself", [](auto* m) { m->reset[0].reading.heard = 1u << 2; },
           "reset[0].reading.heard"},
          {"plan of an env not starting", [](auto* m) { m->plan[0].env = 2; }, "plan[0].env"},
          {"plan env out of range", [](auto* m) { m->plan[0].env = 4; }, "plan[0].env"},
          {"plan repeated", [](auto* m) { m->plan.push_back(m->plan[0]); }, "plan[1].env"},
          {"plan walls short", [](auto* m) { m->plan[0].walls.pop_back(); }, "plan[0].walls"},
          {"plan walls of another size", [](auto* m) { m->reset[0].reading.map_rows = 21; },
           "plan[0].walls"},
      });
}

// At tick 0 every env starts an episode, so each may carry its plan; a
// message without plans is valid (env.floor_plan off).
TEST(BusValidate, PlansAtTickZeroForEveryEnv) {
  ObservationMsg m = testing::Observation(0, 0, 0, 1);
  EXPECT_TRUE(m.plan.empty());
  m.plan.push_back({0, std::vector<uint8_t>(75)});
  EXPECT_TRUE(Validate(m, nullptr));
  m.tick = 1;
  std::string why;
  EXPECT_FALSE(Validate(m, &why));
  EXPECT_NE(why.find("plan[0].env"), std::string::npos) << why;
}

TEST(BusValidate, CrashedDroneMayReportTheCellOffTheMap) {
  ObservationMsg m = testing::Observation(0, 0, 0, 1);
  m.reading[0].active = false;
  m.reading[0].crashed = true;
  m.reading[0].position = {-1, 30};
  EXPECT_TRUE(Validate(m, nullptr));
  m.reading[0].position = {-2, 0};
  EXPECT_FALSE(Validate(m, nullptr));
}

TEST(BusValidate, ActionAndMapDelta) {
  ExpectAllRejected<ActionMsg>(testing::Action(0, 1, 4, 8),
                               {
                                   {"no actions", [](auto* m) { m->actions.clear(); }, "actions"},
                                   {"move 8", [](auto* m) { m->actions[5] = 8; }, "actions[5]"},
                                   {"drone", [](auto* m) { m->drone_id = -3; }, "drone_id"},
                               });
  ExpectAllRejected<MapDeltaMsg>(
      testing::MapDeltas(0, 1, 4),
      {
          {"env order", [](auto* m) { m->env[1].env = 0; }, "env[1].env"},
          {"other drone", [](auto* m) { m->env[0].delta.drone = 2; }, "env[0].drone"},
          {"sizes differ", [](auto* m) { m->env[0].delta.visits.pop_back(); }, "env[0].visits"},
          {"cell out of range", [](auto* m) { m->env[1].delta.cell[0] = -1; }, "env[1].cell"},
          {"obstacle out of range", [](auto* m) { m->env[1].delta.obstacle[0] = 1 << 21; },
           "obstacle"},
          {"episode", [](auto* m) { m->env[0].delta.episode = -1; }, "episode"},
          {"signal sums sizes differ", [](auto* m) { m->env[1].delta.signal_sum.pop_back(); },
           "env[1].signal_sum"},
          {"signal sum above its visits", [](auto* m) { m->env[1].delta.signal_sum[0] = 3.f; },
           "env[1].signal_sum[0]"},
          {"signal sum NaN", [](auto* m) { m->env[1].delta.signal_sum[2] = std::nanf(""); },
           "env[1].signal_sum[2]"},
          {"negative signal sum", [](auto* m) { m->env[1].delta.signal_sum[1] = -0.5f; },
           "env[1].signal_sum[1]"},
          {"incarnation", [](auto* m) { m->incarnation = -7; }, "incarnation"},
          {"position out of range", [](auto* m) { m->env[1].delta.position = -2; },
           "env[1].position"},
          {"position without a step", [](auto* m) { m->env[0].delta.step = -1; },
           "env[0].step"},
          {"relay from the sender", [](auto* m) { m->env[1].delta.relay[0].origin = 1; },
           "env[1].relay[0].origin"},
          {"relay origin out of range", [](auto* m) { m->env[1].delta.relay[0].origin = 255; },
           "relay[0].origin"},
          {"relay longer than the cells", [](auto* m) { m->env[1].delta.relay[0].cells = 4; },
           "env[1].relay.cells"},
          {"relay negative obstacles", [](auto* m) { m->env[1].delta.relay[0].obstacles = -1; },
           "relay[0].obstacles"},
          {"relay position without a step", [](auto* m) { m->env[1].delta.relay[0].step = -1; },
           "relay[0].step"},
      });
}

TEST(BusValidate, GradientAndWeights) {
  GradientMsg g;
  g.agent_id = 7;
  g.samples = 64;
  g.grad.assign(1000, 0.5f);
  ExpectAllRejected<GradientMsg>(
      g, {
             {"nan in grad", [](auto* m) { m->grad[999] = kNan; }, "grad[999]"},
             {"-inf in grad", [](auto* m) { m->grad[0] = -kInf; }, "grad[0]"},
             {"negative nan", [](auto* m) { m->grad[500] = -kNan; }, "grad[500]"},
             {"empty grad", [](auto* m) { m->grad.clear(); }, "grad"},
             {"no samples", [](auto* m) { m->samples = 0; }, "samples"},
             {"agent id", [](auto* m) { m->agent_id = -1; }, "agent_id"},
             {"inf loss", [](auto* m) { m->stats.value_loss = kInf; }, "stats"},
             {"clip fraction", [](auto* m) { m->stats.clip_fraction = 2.f; }, "clip_fraction"},
             {"nan imitation loss", [](auto* m) { m->stats.imitation_loss = kNan; }, "stats"},
             {"agreement", [](auto* m) { m->stats.teacher_agreement = 1.5f; },
              "teacher_agreement"},
             {"negative labelled", [](auto* m) { m->stats.labelled = -1; }, "labelled"},
             {"more labels than samples", [](auto* m) { m->stats.labelled = 65; }, "labelled"},
             {"trainer incarnation", [](auto* m) { m->trainer_incarnation = -1; },
              "trainer_incarnation"},
         });
  ExpectAllRejected<PolicyWeightsMsg>(
      testing::Weights(2, 100),
      {
          {"nan param", [](auto* m) { m->params[3] = kNan; }, "params[3]"},
          {"inf param", [](auto* m) { m->params.back() = kInf; }, "params["},
          {"too many", [](auto* m) { m->params.resize(size_t(kMaxParams) + 1, 0.f); }, "params"},
          {"version", [](auto* m) { m->version = -1; }, "version"},
          {"incarnation", [](auto* m) { m->incarnation = -1; }, "incarnation"},
      });
}

TEST(BusValidate, StatsMemberControlEnumsAndRanges) {
  EpisodeStatsMsg s;
  s.episodes.resize(3);
  ExpectAllRejected<EpisodeStatsMsg>(
      s, {
             {"env", [](auto* m) { m->episodes[1].env = 4096; }, "episodes[1].env"},
             {"crashes", [](auto* m) { m->episodes[2].crashes = -1; }, "episodes[2].crashes"},
             {"return", [](auto* m) { m->episodes[0].episode_return = kNan; },
              "episodes[0].episode_return"},
             {"drone id", [](auto* m) { m->drone_id = -2; }, "drone_id"},
             {"no episodes", [](auto* m) { m->episodes.clear(); }, "episodes"},
             {"too many", [](auto* m) { m->episodes.resize(size_t(kMaxEpisodeRecords) + 1); },
              "episodes"},
         });
  ExpectAllRejected<MemberMsg>(MemberMsg{},
                               {
                                   {"role", [](auto* m) { m->role = MemberRole(3); }, "role"},
                                   {"state", [](auto* m) { m->state = MemberState(-1); }, "state"},
                                   {"heartbeat", [](auto* m) { m->heartbeat = -1; }, "heartbeat"},
                                   {"incarnation", [](auto* m) { m->incarnation = -1; },
                                    "incarnation"},
                                   // What `uavloc status` and `ctl` read (operating.md).
                                   {"host", [](auto* m) { m->host.assign(65, 'h'); }, "host"},
                                   {"pid", [](auto* m) { m->pid = -1; }, "pid"},
                                   {"progress", [](auto* m) { m->progress = -1; }, "progress"},
                                   {"rate nan", [](auto* m) { m->rate = kNan; }, "rate"},
                                   {"rate < 0", [](auto* m) { m->rate = -1.f; }, "rate"},
                                   {"dropped", [](auto* m) { m->dropped_invalid = -1; },
                                    "dropped_invalid"},
                                   {"control_seq", [](auto* m) { m->control_seq = -2; },
                                    "control_seq"},
                                   {"note", [](auto* m) { m->control_note.assign(257, 'n'); },
                                    "control_note"},
                               });
  ExpectAllRejected<ControlMsg>(
      ControlMsg{}, {
                        {"command", [](auto* m) { m->command = ControlCommand(5); }, "command"},
                        {"seq", [](auto* m) { m->seq = -2; }, "seq"},
                        {"suite", [](auto* m) { m->suite.assign(129, 's'); }, "suite"},
                    });
}

TEST(KeepLastQueue, KeepsTheNewestDepthSamplesPerInstance) {
  // GIVEN depth 2 and samples of instances 1 and 2 interleaved
  KeepLastQueue<int> q(2);
  for (int v : {10, 11, 12, 13}) q.Push(1, v);
  q.Push(2, 20);
  q.Push(1, 14);
  // WHEN all are popped
  std::vector<int> got;
  while (!q.empty()) {
    int v = 0;
    q.Pop(&v);
    got.push_back(v);
  }
  // THEN instance 1 kept its newest two (10, 11, 12 were overwritten)
  // and instance 2 its one, in arrival order
  EXPECT_EQ(got, (std::vector<int>{13, 20, 14}));
}

}  // namespace
}  // namespace uavloc::bus
