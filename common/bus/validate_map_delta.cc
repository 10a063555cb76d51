// Receiver-side checks of MapDelta (contract in validate.h): entries, cells,
// the shared readings' sums, positions and env.links' relay segments.
#include "common/bus/validate.h"

#include "common/bus/validate_internal.h"
#include "common/map/map_replica.h"

namespace uavloc::bus {
namespace {

using namespace validate_internal;

// Each sum is of visits[k] readings in [0, 1] (float rounding: a little slack).
bool CheckSignalSums(const MapDelta& d, std::string* why) {
  for (size_t k = 0; k < d.signal_sum.size(); ++k) {
    const float s = d.signal_sum[k];
    if (!Finite(s) || s < 0.f || s > float(d.visits[k]) * 1.0001f + 1e-3f)
      return BadAt(why, "signal_sum", k, s, "finite, in [0, visits]");
  }
  return true;
}

// env.links.relay's segments: origins other than the sender, counts that fit
// the sequences, registers as the sender's own.
bool CheckRelay(const MapDelta& d, std::string* why) {
  if (d.relay.size() > size_t(kMaxDrones)) return Bad(why, "relay", d.relay.size(), "<= 255 entries");
  int64_t cells = 0, obstacles = 0;
  for (size_t i = 0; i < d.relay.size(); ++i) {
    const RelaySegment& r = d.relay[i];
    // The field's name is built only on failure: a valid message allocates nothing.
    auto bad = [&](const char* field, int32_t v, const char* allowed) {
      if (why == nullptr) return false;
      const std::string name = "relay[" + std::to_string(i) + "]." + field;
      return Bad(why, name.c_str(), v, allowed);
    };
    if (r.origin < 0 || r.origin >= kMaxDrones || r.origin == d.drone)
      return bad("origin", r.origin, "[0, 255) and not the sender");
    if (r.cells < 0) return bad("cells", r.cells, ">= 0");
    if (r.obstacles < 0) return bad("obstacles", r.obstacles, ">= 0");
    if (r.position < -1 || r.position >= kMaxCells) return bad("position", r.position, "[-1, 2^20)");
    if (r.step < -1 || (r.step == -1 && r.position != -1))
      return bad("step", r.step, ">= -1, and >= 0 with a position");
    cells += r.cells;
    obstacles += r.obstacles;
  }
  if (cells > int64_t(d.cell.size()))
    return Bad(why, "relay.cells", cells, "a sum of at most the cell entries");
  if (obstacles > int64_t(d.obstacle.size()))
    return Bad(why, "relay.obstacles", obstacles, "a sum of at most the obstacle entries");
  return true;
}

}  // namespace

bool Validate(const MapDeltaMsg& m, std::string* why) {
  if (!CheckIds(m.world_id, m.drone_id, m.tick, why)) return false;
  if (m.incarnation < 0) return Bad(why, "incarnation", m.incarnation, ">= 0");
  if (m.env.size() > size_t(kMaxEnvs)) return Bad(why, "env", m.env.size(), "<= 4096 entries");
  int32_t prev = -1;
  for (size_t i = 0; i < m.env.size(); ++i) {
    const EnvMapDelta& d = m.env[i];
    bool ok = true;
    if (d.env <= prev || d.env >= kMaxEnvs)
      ok = Bad(why, "env", d.env, "ascending in [0, 4096)");
    else if (d.delta.drone != m.drone_id)
      ok = Bad(why, "drone", d.delta.drone, "== drone_id");
    else if (d.delta.episode < 0)
      ok = Bad(why, "episode", d.delta.episode, ">= 0");
    else if (d.delta.visits.size() != d.delta.cell.size())
      ok = Bad(why, "visits", d.delta.visits.size(), "as many entries as cell");
    else if (d.delta.position < -1 || d.delta.position >= kMaxCells)
      ok = Bad(why, "position", d.delta.position, "[-1, 2^20)");
    else if (d.delta.step < -1 || (d.delta.step == -1 && d.delta.position != -1))
      ok = Bad(why, "step", d.delta.step, ">= -1, and >= 0 with a position");
    else if (!d.delta.signal_sum.empty() && d.delta.signal_sum.size() != d.delta.cell.size())
      ok = Bad(why, "signal_sum", d.delta.signal_sum.size(), "0 or as many entries as cell");
    else if (!CheckSignalSums(d.delta, why))
      ok = false;
    else
      ok = CheckCells(d.delta.cell, "cell", why) &&
           CheckCells(d.delta.obstacle, "obstacle", why) && CheckRelay(d.delta, why);
    if (!ok) return In(why, "env", i);
    prev = d.env;
  }
  return true;
}

}  // namespace uavloc::bus
