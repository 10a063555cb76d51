// Plain C++ mirrors of the wire types in idl/uavloc.idl — what node code reads
// and writes. No vendor type ever leaves common/bus/{fastdds,cyclonedds}/; each
// backend converts these structs to and from its generated types in one place.
// Field meanings, units and what counts as invalid are stated once, in the IDL;
// the limits are enforced by Validate() (validate.h) on every received sample.
// Sensor readings and map deltas reuse the project's own structs
// (common/sensing/sensor.h, common/map/map_replica.h) so nodes need no second conversion.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/map/map_replica.h"
#include "common/sensing/sensor.h"

namespace uavloc::bus {

// First reading of the next episode of `env` (the world auto-resets).
struct EnvReset {
  int32_t env = 0;
  SensorReading reading;
};

// env.floor_plan: the walls of the building env `env` starts an episode in,
// packed as common/map/wall_bits.h does.
struct EnvPlan {
  int32_t env = 0;
  std::vector<uint8_t> walls;
};

// World -> agent: the readings of one drone in all B envs after world tick `tick`.
struct ObservationMsg {
  int32_t world_id = 0;  // @key
  int32_t drone_id = 0;  // @key
  int64_t tick = 0;
  int64_t incarnation = 0;  // the world's (MemberMsg::incarnation); larger = restarted world
  std::vector<SensorReading> reading;  // [env]
  std::vector<EnvReset> reset;         // exactly the envs with reading[env].done, ascending
  std::vector<EnvPlan> plan;           // env.floor_plan: the envs starting an episode, ascending
};

// Agent -> world: one move index in [0, 8) per env, answering Observation `tick`.
struct ActionMsg {
  int32_t world_id = 0;  // @key
  int32_t drone_id = 0;  // @key
  int64_t tick = 0;
  std::vector<uint8_t> actions;  // [env]
};

// One env's part of a MapDelta. delta.drone always equals MapDeltaMsg::drone_id
// (the DDS backends fill it from there on receipt).
struct EnvMapDelta {
  int32_t env = 0;
  MapDelta delta;
};

// Agent -> agents: one drone's changed cells in every env that changed this tick.
struct MapDeltaMsg {
  int32_t world_id = 0;  // @key
  int32_t drone_id = 0;  // @key
  int64_t tick = 0;
  int64_t incarnation = 0;  // of the world whose episodes these cells belong to
  std::vector<EnvMapDelta> env;  // at most one entry per env
};

struct RolloutStats {
  float policy_loss = 0.f;
  float value_loss = 0.f;
  float entropy = 0.f;
  float approx_kl = 0.f;
  float clip_fraction = 0.f;
  float explained_variance = 0.f;
  float grad_norm = 0.f;
  float mean_reward = 0.f;
  int32_t episodes = 0;
  float imitation_loss = 0.f;     // over the labelled samples (learner.imitation_coef)
  float teacher_agreement = 0.f;  // [0, 1]
  int32_t labelled = 0;           // samples with a teacher label
};

// Agent -> trainer: one local PPO gradient.
struct GradientMsg {
  int32_t agent_id = 0;  // @key
  int32_t world_id = 0;
  int32_t drone_id = 0;
  int64_t policy_version = 0;
  int64_t trainer_incarnation = 0;  // PolicyWeightsMsg::incarnation of the weights used
  int64_t round = 0;
  int64_t samples = 0;
  std::vector<float> grad;
  RolloutStats stats;
};

// Trainer -> agents (TRANSIENT_LOCAL, depth 1).
struct PolicyWeightsMsg {
  int64_t version = 0;
  int64_t round = 0;
  int64_t env_steps = 0;
  int64_t incarnation = 0;  // the trainer's: a larger one replaces any version (resumed trainer)
  std::vector<float> params;
};

struct EpisodeRecord {
  int32_t env = 0;
  int64_t episode = 0;
  bool success = false;
  int32_t steps = 0;
  int32_t crashes = 0;
  float episode_return = 0.f;
};
struct EpisodeStatsMsg {
  int32_t world_id = 0;
  int32_t drone_id = -1;  // -1: the world's swarm summaries
  std::vector<EpisodeRecord> episodes;
};

// Enum values equal the IDL's (ROLE_WORLD = 0, ...). Values read off the wire
// may lie outside the enumerators; Validate() rejects them.
enum class MemberRole : int32_t { kWorld = 0, kAgent = 1, kTrainer = 2 };
enum class MemberState : int32_t { kJoining = 0, kReady = 1, kRunning = 2, kLeaving = 3 };
inline constexpr int32_t kNumMemberRoles = 3;
inline constexpr int32_t kNumMemberStates = 4;

struct MemberMsg {
  MemberRole role = MemberRole::kWorld;  // @key
  int32_t id = 0;                        // @key
  int32_t world_id = -1;
  int32_t drone_id = -1;
  int64_t heartbeat = 0;
  MemberState state = MemberState::kJoining;
  int64_t policy_version = -1;
  int64_t incarnation = 0;  // microseconds since the epoch at process start (DESIGN §7)
  // For `uavloc status` and the `uavloc ctl` acknowledgement (IDL Member).
  std::string host;
  int32_t pid = 0;
  int64_t progress = 0;  // ticks (world, agent) or rounds (trainer)
  float rate = 0.f;      // progress per second
  int64_t dropped_invalid = 0, dropped_other = 0;
  bool paused = false;
  int64_t control_seq = -1;  // last Control.seq carried out
  bool control_ok = false;
  std::string control_note;
  int64_t cert_expiry = 0;  // its security certificate's expiry, Unix seconds; 0 = insecure
};
inline constexpr size_t kMaxHostName = 64, kMaxControlNote = 256, kMaxSuiteName = 128;

enum class ControlCommand : int32_t {
  kStart = 0,
  kStop = 1,
  kPause = 2,
  kEval = 3,
  kCheckpoint = 4
};
inline constexpr int32_t kNumControlCommands = 5;

struct ControlMsg {
  int64_t seq = 0;
  ControlCommand command = ControlCommand::kStart;
  int64_t argument = 0;
  std::string suite;  // COMMAND_EVAL: "" = the config's eval.suite
};

// ---------------------------------------------------------------- kinds
// One tag per message type; topics.h maps each topic to one kind.
enum class MsgKind : int {
  kObservation,
  kAction,
  kMapDelta,
  kGradient,
  kPolicyWeights,
  kEpisodeStats,
  kMember,
  kControl,
};
inline constexpr int kNumMsgKinds = 8;
const char* MsgKindName(MsgKind kind);

template <class T>
struct KindOf;
template <>
struct KindOf<ObservationMsg> {
  static constexpr MsgKind kValue = MsgKind::kObservation;
};
template <>
struct KindOf<ActionMsg> {
  static constexpr MsgKind kValue = MsgKind::kAction;
};
template <>
struct KindOf<MapDeltaMsg> {
  static constexpr MsgKind kValue = MsgKind::kMapDelta;
};
template <>
struct KindOf<GradientMsg> {
  static constexpr MsgKind kValue = MsgKind::kGradient;
};
template <>
struct KindOf<PolicyWeightsMsg> {
  static constexpr MsgKind kValue = MsgKind::kPolicyWeights;
};
template <>
struct KindOf<EpisodeStatsMsg> {
  static constexpr MsgKind kValue = MsgKind::kEpisodeStats;
};
template <>
struct KindOf<MemberMsg> {
  static constexpr MsgKind kValue = MsgKind::kMember;
};
template <>
struct KindOf<ControlMsg> {
  static constexpr MsgKind kValue = MsgKind::kControl;
};

template <class T>
struct Tag {
  using Type = T;
};

// Calls f(Tag<T>{}) for the message type T of `kind` and returns its result:
// the one switch that backends use to instantiate their per-type templates.
template <class F>
decltype(auto) VisitKind(MsgKind kind, F&& f) {
  switch (kind) {
    case MsgKind::kObservation:
      return f(Tag<ObservationMsg>{});
    case MsgKind::kAction:
      return f(Tag<ActionMsg>{});
    case MsgKind::kMapDelta:
      return f(Tag<MapDeltaMsg>{});
    case MsgKind::kGradient:
      return f(Tag<GradientMsg>{});
    case MsgKind::kPolicyWeights:
      return f(Tag<PolicyWeightsMsg>{});
    case MsgKind::kEpisodeStats:
      return f(Tag<EpisodeStatsMsg>{});
    case MsgKind::kMember:
      return f(Tag<MemberMsg>{});
    case MsgKind::kControl:
      break;
  }
  return f(Tag<ControlMsg>{});
}

// The DDS instance a sample belongs to (its @key fields packed; 0 if keyless).
// Keep-last depth applies per instance, as in DDS.
inline uint64_t InstanceKey(const ObservationMsg& m) {
  return (uint64_t(uint32_t(m.world_id)) << 32) | uint32_t(m.drone_id);
}
inline uint64_t InstanceKey(const ActionMsg& m) {
  return (uint64_t(uint32_t(m.world_id)) << 32) | uint32_t(m.drone_id);
}
inline uint64_t InstanceKey(const MapDeltaMsg& m) {
  return (uint64_t(uint32_t(m.world_id)) << 32) | uint32_t(m.drone_id);
}
inline uint64_t InstanceKey(const GradientMsg& m) { return uint32_t(m.agent_id); }
inline uint64_t InstanceKey(const PolicyWeightsMsg&) { return 0; }
inline uint64_t InstanceKey(const EpisodeStatsMsg&) { return 0; }
inline uint64_t InstanceKey(const MemberMsg& m) {
  return (uint64_t(uint32_t(m.role)) << 32) | uint32_t(m.id);
}
inline uint64_t InstanceKey(const ControlMsg&) { return 0; }

// Whether the IDL type of `kind` has @key fields.
constexpr bool IsKeyed(MsgKind kind) {
  return kind == MsgKind::kObservation || kind == MsgKind::kAction || kind == MsgKind::kMapDelta ||
         kind == MsgKind::kGradient || kind == MsgKind::kMember;
}

}  // namespace uavloc::bus
