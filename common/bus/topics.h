// Every topic that crosses the bus: name, message type, direction and QoS
// profile — the one list (like PX4's dds_topics.yaml). Backends take all QoS
// from here; node code only names a Topic.
//
// QoS choices (DESIGN §4):
// - Observation / Action: reliable, volatile, keep-last 16 per (world, drone).
//   The world and its agents run in lock step, so at most one or two samples
//   per instance are in flight; 16 is slack, never a queue.
// - MapDelta: reliable, volatile, keep-last 64 per (world, drone). The CRDT
//   would tolerate best-effort, but then DDS runs would see different maps
//   than in-process runs on the same seed whenever a fragment is lost; loss is
//   instead injected on purpose (env.map_delta_drop). Keep-last (not keep-all)
//   means a slow peer can never block the sender: a delta it misses is healed
//   by the periodic full-state delta (env.map_full_sync_every).
// - Gradient: reliable, keep-last 4 per agent (~1.2 MB each).
// - PolicyWeights: reliable, TRANSIENT_LOCAL, depth 1: a late-joining agent gets
//   the current policy (Cyclone also gets durability_service history depth 1).
// - EpisodeStats: reliable, keep-last 1024 (keyless; one batch per writer and rollout).
// - Member: best-effort heartbeats, keep-last 1 per member; a lost one is
//   superseded by the next.
// - Control: reliable, TRANSIENT_LOCAL depth 1: the latest order stands and a
//   late joiner follows it (ControlMsg::seq deduplicates).
#pragma once

#include <array>

#include "common/bus/messages.h"

namespace uavloc::bus {

enum class Topic : int {
  kObservation,
  kAction,
  kMapDelta,
  kGradient,
  kWeights,
  kEpisodeStats,
  kMember,
  kControl,
};
inline constexpr int kNumTopics = 8;

enum class Reliability { kBestEffort, kReliable };
enum class Durability { kVolatile, kTransientLocal };

// A named QoS profile. depth = KEEP_LAST depth per instance on writer and reader
// (and the transient-local history a late joiner receives).
struct QosProfile {
  const char* name;
  Reliability reliability;
  Durability durability;
  int depth;
};

inline constexpr QosProfile kQosLockStep{"lock_step", Reliability::kReliable, Durability::kVolatile,
                                         16};
inline constexpr QosProfile kQosMapDelta{"map_delta", Reliability::kReliable, Durability::kVolatile,
                                         64};
inline constexpr QosProfile kQosBulk{"bulk", Reliability::kReliable, Durability::kVolatile, 4};
inline constexpr QosProfile kQosLatched{"latched", Reliability::kReliable,
                                        Durability::kTransientLocal, 1};
inline constexpr QosProfile kQosStats{"stats", Reliability::kReliable, Durability::kVolatile, 1024};
inline constexpr QosProfile kQosHeartbeat{"heartbeat", Reliability::kBestEffort,
                                          Durability::kVolatile, 1};

struct TopicSpec {
  Topic topic;
  const char* name;       // DDS topic name
  MsgKind kind;           // message type (messages.h)
  const char* type_name;  // wire type name, identical for both vendors
  const char* writers;    // who publishes
  const char* readers;    // who subscribes
  QosProfile qos;
};

// Indexed by Topic.
inline constexpr std::array<TopicSpec, kNumTopics> kTopics = {{
    {Topic::kObservation, "uavloc/world/obs", MsgKind::kObservation, "uavloc::wire::Observation",
     "world", "agent", kQosLockStep},
    {Topic::kAction, "uavloc/agent/action", MsgKind::kAction, "uavloc::wire::Action", "agent",
     "world", kQosLockStep},
    {Topic::kMapDelta, "uavloc/agent/map_delta", MsgKind::kMapDelta, "uavloc::wire::MapDelta",
     "agent", "agent (same world)", kQosMapDelta},
    {Topic::kGradient, "uavloc/agent/gradient", MsgKind::kGradient, "uavloc::wire::Gradient",
     "agent", "trainer", kQosBulk},
    {Topic::kWeights, "uavloc/trainer/weights", MsgKind::kPolicyWeights,
     "uavloc::wire::PolicyWeights", "trainer", "agent", kQosLatched},
    {Topic::kEpisodeStats, "uavloc/world/episode_stats", MsgKind::kEpisodeStats,
     "uavloc::wire::EpisodeStats", "world, agent", "trainer", kQosStats},
    {Topic::kMember, "uavloc/member", MsgKind::kMember, "uavloc::wire::Member", "everyone",
     "everyone", kQosHeartbeat},
    {Topic::kControl, "uavloc/control", MsgKind::kControl, "uavloc::wire::Control",
     "operator, trainer", "everyone", kQosLatched},
}};

constexpr const TopicSpec& Spec(Topic t) { return kTopics[static_cast<int>(t)]; }

// The table is indexed by Topic; keep it so.
static_assert([] {
  for (int i = 0; i < kNumTopics; ++i)
    if (static_cast<int>(kTopics[i].topic) != i) return false;
  return true;
}());

}  // namespace uavloc::bus
