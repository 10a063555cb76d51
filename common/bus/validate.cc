#include "common/bus/validate.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/map/map_io.h"
#include "common/map/map_replica.h"
#include "common/bus/validate_internal.h"
#include "common/map/wall_bits.h"

namespace uavloc::bus {

static_assert(kMaxMapSide == ::uavloc::kMaxMapSide, "keep in step with map_io.h");
static_assert(kMaxDrones == MapReplica::kMaxDrones, "keep in step with map_replica.h");

namespace {

using namespace validate_internal;

// Index of the first non-finite value, or -1. The fast path is one branch-free
// pass: inf and NaN are the bit patterns whose |bits| are at or above
// 0x7f800000 (all exponent bits set), and an integer max over them vectorises,
// where a per-value float test did not (that test was a quarter of a training
// round's CPU, on 1.3 MB of gradient and as much of weights: bench_fanin).
int64_t FirstNonFinite(const std::vector<float>& v) {
  uint32_t worst = 0;
  for (float x : v) worst = std::max(worst, std::bit_cast<uint32_t>(x) & 0x7fffffffu);
  if (worst < 0x7f800000u) return -1;
  for (size_t i = 0; i < v.size(); ++i)
    if (!Finite(v[i])) return int64_t(i);
  return -1;
}
bool CheckParams(const std::vector<float>& v, const char* field, std::string* why) {
  if (v.empty() || int64_t(v.size()) > kMaxParams)
    return Bad(why, field, v.size(), "[1, 16M] floats");
  int64_t i = FirstNonFinite(v);
  if (i >= 0) return BadAt(why, field, size_t(i), v[size_t(i)], "finite");
  return true;
}
}  // namespace

bool Validate(const SensorReading& r, std::string* why) {
  if (r.map_rows < 1 || r.map_rows > kMaxMapSide)
    return Bad(why, "map_rows", r.map_rows, "[1, 1024]");
  if (r.map_cols < 1 || r.map_cols > kMaxMapSide)
    return Bad(why, "map_cols", r.map_cols, "[1, 1024]");
  // A crashed drone may report the cell it crashed into, one step off the map.
  const int lo = r.active ? 0 : -1;
  if (r.position.row < lo || r.position.row > r.map_rows - 1 + (r.active ? 0 : 1))
    return Bad(why, "row", r.position.row, r.active ? "[0, map_rows)" : "[-1, map_rows]");
  if (r.position.col < lo || r.position.col > r.map_cols - 1 + (r.active ? 0 : 1))
    return Bad(why, "col", r.position.col, r.active ? "[0, map_cols)" : "[-1, map_cols]");
  if (!CheckFlags(r.obstacle.data(), kNumActions, "obstacle", why)) return false;
  if (!CheckFlags(r.neighbour.data(), kNumQuadrants, "neighbour", why)) return false;
  if (!CheckFlags(r.drone.data(), kNumActions, "drone", why)) return false;
  if (!Finite(r.signal) || r.signal < 0.f || r.signal > 1.f)
    return Bad(why, "signal", r.signal, "[0, 1]");
  if (r.crashed && r.active) return Bad(why, "crashed", 1, "0 while active");
  if ((r.success || r.truncated) && !r.done)
    return Bad(why, "done", 0, "1 when success or truncated");
  if (r.step < 0 || r.step > kMaxEpisodeSteps) return Bad(why, "step", r.step, "[0, 2^24]");
  if (r.episode < 0) return Bad(why, "episode", r.episode, ">= 0");
  return true;
}

bool Validate(const ObservationMsg& m, std::string* why) {
  if (!CheckIds(m.world_id, m.drone_id, m.tick, why)) return false;
  if (m.incarnation < 0) return Bad(why, "incarnation", m.incarnation, ">= 0");
  const size_t envs = m.reading.size();
  if (envs < 1 || envs > size_t(kMaxEnvs)) return Bad(why, "reading", envs, "[1, 4096] entries");
  size_t done = 0;
  // env.links: a drone never hears itself (its own bit; masks have 32 bits).
  const uint32_t own_bit = m.drone_id < 32 ? 1u << m.drone_id : 0u;
  for (size_t e = 0; e < envs; ++e) {
    const bool ok = Validate(m.reading[e], why) &&
                    ((m.reading[e].heard & own_bit) == 0 ||
                     Bad(why, "heard", m.reading[e].heard, "without this drone's own bit"));
    if (!ok) return In(why, "reading", e);
    done += m.reading[e].done ? 1 : 0;
  }
  if (m.reset.size() != done) return Bad(why, "reset", m.reset.size(), "one entry per done env");
  int32_t prev = -1;
  for (size_t i = 0; i < m.reset.size(); ++i) {
    const EnvReset& r = m.reset[i];
    if (r.env <= prev || r.env >= int32_t(envs)) {
      Bad(why, "env", r.env, "ascending in [0, B)");
      return In(why, "reset", i);
    }
    if (!m.reading[r.env].done) return Bad(why, "reset.env", r.env, "an env whose reading is done");
    const bool ok = Validate(r.reading, why) &&
                    ((r.reading.heard & own_bit) == 0 ||
                     Bad(why, "heard", r.reading.heard, "without this drone's own bit"));
    if (!ok) {
      if (why != nullptr) *why = "reading." + *why;
      return In(why, "reset", i);
    }
    if (r.reading.done || r.reading.step != 0 || r.reading.episode <= m.reading[r.env].episode) {
      Bad(why, "reading.step", r.reading.step,
          "a fresh episode: step 0, not done, episode after the one that ended");
      return In(why, "reset", i);
    }
    prev = r.env;
  }
  // env.floor_plan: a plan per env starting an episode (every env at tick 0,
  // else one in reset), sized by that episode's first reading.
  prev = -1;
  size_t next_reset = 0;
  for (size_t i = 0; i < m.plan.size(); ++i) {
    const EnvPlan& p = m.plan[i];
    if (p.env <= prev || p.env >= int32_t(envs)) {
      Bad(why, "env", p.env, "ascending in [0, B)");
      return In(why, "plan", i);
    }
    while (next_reset < m.reset.size() && m.reset[next_reset].env < p.env) ++next_reset;
    const bool resets = next_reset < m.reset.size() && m.reset[next_reset].env == p.env;
    if (m.tick != 0 && !resets) {
      Bad(why, "env", p.env, "an env starting an episode (tick 0, or one in reset)");
      return In(why, "plan", i);
    }
    const SensorReading& first = resets ? m.reset[next_reset].reading : m.reading[size_t(p.env)];
    if (p.walls.size() != WallBytes(first.map_rows, first.map_cols)) {
      Bad(why, "walls", p.walls.size(), "(map_rows x map_cols + 7) / 8 octets of the first reading");
      return In(why, "plan", i);
    }
    prev = p.env;
  }
  return true;
}

bool Validate(const ActionMsg& m, std::string* why) {
  if (!CheckIds(m.world_id, m.drone_id, m.tick, why)) return false;
  if (m.actions.empty() || m.actions.size() > size_t(kMaxEnvs))
    return Bad(why, "actions", m.actions.size(), "[1, 4096] entries");
  for (size_t e = 0; e < m.actions.size(); ++e)
    if (m.actions[e] >= kNumActions) return BadAt(why, "actions", e, m.actions[e], "[0, 8)");
  return true;
}
bool Validate(const GradientMsg& m, std::string* why) {
  if (m.agent_id < 0 || m.agent_id >= kMaxAgents)
    return Bad(why, "agent_id", m.agent_id, "[0, 1024 * 255)");
  if (!CheckIds(m.world_id, m.drone_id, 0, why)) return false;
  if (m.policy_version < 0) return Bad(why, "policy_version", m.policy_version, ">= 0");
  if (m.trainer_incarnation < 0)
    return Bad(why, "trainer_incarnation", m.trainer_incarnation, ">= 0");
  if (m.round < 0) return Bad(why, "round", m.round, ">= 0");
  if (m.samples <= 0) return Bad(why, "samples", m.samples, "> 0");
  if (!CheckParams(m.grad, "grad", why)) return false;
  const RolloutStats& s = m.stats;
  for (float x : {s.policy_loss, s.value_loss, s.entropy, s.approx_kl, s.clip_fraction,
                  s.explained_variance, s.grad_norm, s.mean_reward, s.imitation_loss,
                  s.teacher_agreement})
    if (!Finite(x)) return Bad(why, "stats", x, "finite values");
  if (s.clip_fraction < 0.f || s.clip_fraction > 1.f)
    return Bad(why, "stats.clip_fraction", s.clip_fraction, "[0, 1]");
  if (s.teacher_agreement < 0.f || s.teacher_agreement > 1.f)
    return Bad(why, "stats.teacher_agreement", s.teacher_agreement, "[0, 1]");
  if (s.episodes < 0) return Bad(why, "stats.episodes", s.episodes, ">= 0");
  if (s.labelled < 0 || s.labelled > m.samples)
    return Bad(why, "stats.labelled", s.labelled, "[0, samples]");
  return true;
}

bool Validate(const PolicyWeightsMsg& m, std::string* why) {
  if (m.version < 0) return Bad(why, "version", m.version, ">= 0");
  if (m.round < 0) return Bad(why, "round", m.round, ">= 0");
  if (m.env_steps < 0) return Bad(why, "env_steps", m.env_steps, ">= 0");
  if (m.incarnation < 0) return Bad(why, "incarnation", m.incarnation, ">= 0");
  return CheckParams(m.params, "params", why);
}

bool Validate(const EpisodeStatsMsg& m, std::string* why) {
  if (m.world_id < 0 || m.world_id >= kMaxWorlds)
    return Bad(why, "world_id", m.world_id, "[0, 1024)");
  if (m.drone_id < -1 || m.drone_id >= kMaxDrones)
    return Bad(why, "drone_id", m.drone_id, "[-1, 255)");
  if (m.episodes.empty() || m.episodes.size() > size_t(kMaxEpisodeRecords))
    return Bad(why, "episodes", m.episodes.size(), "[1, 8192] entries");
  for (size_t i = 0; i < m.episodes.size(); ++i) {
    const EpisodeRecord& e = m.episodes[i];
    bool ok = true;
    if (e.env < 0 || e.env >= kMaxEnvs)
      ok = Bad(why, "env", e.env, "[0, 4096)");
    else if (e.episode < 0)
      ok = Bad(why, "episode", e.episode, ">= 0");
    else if (e.steps < 0 || e.steps > kMaxEpisodeSteps)
      ok = Bad(why, "steps", e.steps, "[0, 2^24]");
    else if (e.crashes < 0 || e.crashes > kMaxDrones)
      ok = Bad(why, "crashes", e.crashes, "[0, 255]");
    else if (!Finite(e.episode_return))
      ok = Bad(why, "episode_return", e.episode_return, "finite");
    if (!ok) return In(why, "episodes", i);
  }
  return true;
}

bool Validate(const MemberMsg& m, std::string* why) {
  const int32_t role = static_cast<int32_t>(m.role), state = static_cast<int32_t>(m.state);
  if (role < 0 || role >= kNumMemberRoles) return Bad(why, "role", role, "WORLD, AGENT, TRAINER");
  if (m.id < 0 || m.id >= kMaxAgents) return Bad(why, "id", m.id, "[0, 1024 * 255)");
  if (m.world_id < -1 || m.world_id >= kMaxWorlds)
    return Bad(why, "world_id", m.world_id, "[-1, 1024)");
  if (m.drone_id < -1 || m.drone_id >= kMaxDrones)
    return Bad(why, "drone_id", m.drone_id, "[-1, 255)");
  if (m.heartbeat < 0) return Bad(why, "heartbeat", m.heartbeat, ">= 0");
  if (state < 0 || state >= kNumMemberStates)
    return Bad(why, "state", state, "JOINING, READY, RUNNING, LEAVING");
  if (m.policy_version < -1) return Bad(why, "policy_version", m.policy_version, ">= -1");
  if (m.incarnation < 0) return Bad(why, "incarnation", m.incarnation, ">= 0");
  if (m.host.size() > kMaxHostName) return Bad(why, "host length", m.host.size(), "<= 64");
  if (m.pid < 0) return Bad(why, "pid", m.pid, ">= 0");
  if (m.progress < 0) return Bad(why, "progress", m.progress, ">= 0");
  if (!Finite(m.rate) || m.rate < 0) return Bad(why, "rate", m.rate, "finite, >= 0");
  if (m.dropped_invalid < 0) return Bad(why, "dropped_invalid", m.dropped_invalid, ">= 0");
  if (m.dropped_other < 0) return Bad(why, "dropped_other", m.dropped_other, ">= 0");
  if (m.control_seq < -1) return Bad(why, "control_seq", m.control_seq, ">= -1");
  if (m.cert_expiry < 0) return Bad(why, "cert_expiry", m.cert_expiry, ">= 0");
  if (m.control_note.size() > kMaxControlNote)
    return Bad(why, "control_note length", m.control_note.size(), "<= 256");
  return true;
}

bool Validate(const ControlMsg& m, std::string* why) {
  const int32_t command = static_cast<int32_t>(m.command);
  if (m.seq < 0) return Bad(why, "seq", m.seq, ">= 0");
  if (command < 0 || command >= kNumControlCommands)
    return Bad(why, "command", command, "START, STOP, PAUSE, EVAL, CHECKPOINT");
  if (m.suite.size() > kMaxSuiteName) return Bad(why, "suite length", m.suite.size(), "<= 128");
  return true;
}

namespace {
std::array<std::atomic<int64_t>, kNumMsgKinds> g_invalid{};
std::array<std::atomic<bool>, kNumMsgKinds> g_logged{};
}  // namespace

void RecordInvalid(MsgKind kind, const char* where, const std::string& why) {
  const int k = static_cast<int>(kind);
  g_invalid[k].fetch_add(1, std::memory_order_relaxed);
  if (!g_logged[k].exchange(true)) {
    std::fprintf(stderr,
                 "uavloc bus: dropped an invalid %s at %s: %s (further invalid %s samples are "
                 "counted, not logged)\n",
                 MsgKindName(kind), where, why.c_str(), MsgKindName(kind));
  }
}

int64_t InvalidCount(MsgKind kind) {
  return g_invalid[static_cast<int>(kind)].load(std::memory_order_relaxed);
}

}  // namespace uavloc::bus
