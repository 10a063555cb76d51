// Receiver-side checks of every bus message (the limits of idl/uavloc.idl).
// A sample from the wire may be garbled or hostile: readers run Validate() on
// each one after conversion and drop what fails, so node code only ever sees
// messages whose sizes agree, ids lie in range and floats are finite. Writers
// run it too (TopicWriter::Write) so a sender bug is reported at its source.
//
// Validate(msg, why): true if valid; else false and, if `why` is not null, a
// one-line reason naming the field, its value and the allowed range, e.g.
// "reading[3].signal = nan (allowed [0, 1])". Never allocates on success.
// Thread-safe (pure functions; the drop counters are atomic).
#pragma once

#include <cstdint>
#include <string>

#include "common/bus/messages.h"

namespace uavloc::bus {

// Limits (inclusive upper bounds unless "< ").
// Map and drone limits equal those of the libraries that consume the messages
// (map_io.h kMaxMapSide, MapReplica::kMaxDrones; checked in validate.cc), so a
// valid message can never make MapReplica::Reset throw.
inline constexpr int32_t kMaxWorlds = 1024;                      // world_id < kMaxWorlds
inline constexpr int32_t kMaxDrones = 255;                       // drone_id < kMaxDrones
inline constexpr int32_t kMaxEnvs = 4096;                        // B, env < kMaxEnvs
inline constexpr int32_t kMaxMapSide = 1024;                     // map rows / cols
inline constexpr int32_t kMaxCells = kMaxMapSide * kMaxMapSide;  // cell index < kMaxCells
inline constexpr int32_t kMaxEpisodeSteps = 1 << 24;      // SensorReading.step, EpisodeRecord.steps
// EpisodeStats.episodes: a writer sends its batch once it holds kMaxEnvs, and
// one tick adds fewer than kMaxEnvs more.
inline constexpr int32_t kMaxEpisodeRecords = 2 * kMaxEnvs;
inline constexpr int64_t kMaxParams = int64_t{16} << 20;  // gradient / weights floats (64 MiB)
inline constexpr int32_t kMaxAgents = kMaxWorlds * kMaxDrones;  // agent_id < kMaxAgents

bool Validate(const SensorReading& r, std::string* why);
bool Validate(const ObservationMsg& m, std::string* why);
bool Validate(const ActionMsg& m, std::string* why);
bool Validate(const MapDeltaMsg& m, std::string* why);
bool Validate(const GradientMsg& m, std::string* why);
bool Validate(const PolicyWeightsMsg& m, std::string* why);
bool Validate(const EpisodeStatsMsg& m, std::string* why);
bool Validate(const MemberMsg& m, std::string* why);
bool Validate(const ControlMsg& m, std::string* why);

// Process-wide accounting of dropped samples, per message kind. Record() counts
// one drop and prints `why` to stderr the first time a kind is dropped (then
// only the count grows: a flood of bad samples must not flood the log).
// `where` names the receiving side (e.g. "fastdds reader uavloc/world/obs").
void RecordInvalid(MsgKind kind, const char* where, const std::string& why);
int64_t InvalidCount(MsgKind kind);

}  // namespace uavloc::bus
