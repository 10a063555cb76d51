// Helpers of the receiver-side checks (validate.cc, validate_map_delta.cc):
// the one-line reasons ("reading[3].signal = nan (allowed [0, 1])") and the
// checks several messages share. Internal to common/bus/.
#pragma once

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "common/bus/validate.h"

namespace uavloc::bus::validate_internal {

// Writes "<field> = <value> (allowed <allowed>)" to *why (if wanted); false.
template <class V>
bool Bad(std::string* why, const char* field, const V& value, const char* allowed) {
  if (why != nullptr) {
    std::ostringstream os;
    if constexpr (std::is_integral_v<V>) {
      os << field << " = " << +value << " (allowed " << allowed << ")";
    } else {
      os << field << " = " << value << " (allowed " << allowed << ")";
    }
    *why = os.str();
  }
  return false;
}

// Prefixes the reason of a failed element check with "seq[i]." (only on failure).
inline bool In(std::string* why, const char* seq, size_t i) {
  if (why != nullptr) *why = std::string(seq) + "[" + std::to_string(i) + "]." + *why;
  return false;
}

// "<seq>[i] = <value> (allowed <allowed>)".
template <class V>
bool BadAt(std::string* why, const char* seq, size_t i, const V& value, const char* allowed) {
  if (why == nullptr) return false;
  const std::string field = std::string(seq) + "[" + std::to_string(i) + "]";
  return Bad(why, field.c_str(), value, allowed);
}

inline bool Finite(float x) { return std::fabs(x) <= FLT_MAX; }  // false for NaN and inf

inline bool CheckIds(int32_t world_id, int32_t drone_id, int64_t tick, std::string* why) {
  if (world_id < 0 || world_id >= kMaxWorlds) return Bad(why, "world_id", world_id, "[0, 1024)");
  if (drone_id < 0 || drone_id >= kMaxDrones) return Bad(why, "drone_id", drone_id, "[0, 255)");
  if (tick < 0) return Bad(why, "tick", tick, ">= 0");
  return true;
}

inline bool CheckFlags(const uint8_t* f, int n, const char* field, std::string* why) {
  for (int i = 0; i < n; ++i)
    if (f[i] > 1) return Bad(why, field, f[i], "0 or 1");
  return true;
}

inline bool CheckCells(const std::vector<int32_t>& cells, const char* field, std::string* why) {
  if (cells.size() > size_t(kMaxCells)) return Bad(why, field, cells.size(), "<= 2^20 entries");
  for (int32_t c : cells)
    if (c < 0 || c >= kMaxCells) return Bad(why, field, c, "[0, 2^20)");
  return true;
}

}  // namespace uavloc::bus::validate_internal
