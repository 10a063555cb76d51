// Per-drone DDS partitions (docs/security.md, "Per-drone permissions"). Each
// agent publishes its Action, MapDelta and Gradient in its own drone's
// partition, DronePartition(w, d) = "w<w>.d<d>", and make_pki.sh grants an
// agent's certificate publish on that partition alone; readers of these
// topics subscribe to every partition (the pattern "*") and to the default
// one (the test tools' writers). Access control stops agent0.1 from creating
// a writer in w0.d0; KeyMatchesPartition, run by the readers' backends on
// every sample, stops it from writing drone 0's key in its own partition.
// Together: a captured drone speaks only for itself. Pure functions, no
// vendor header; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "common/bus/messages.h"
#include "common/bus/topics.h"

namespace uavloc::bus {

constexpr bool PerDrone(Topic t) {
  return t == Topic::kAction || t == Topic::kMapDelta || t == Topic::kGradient;
}
std::string DronePartition(int world_id, int drone_id);
// What a reader of a per-drone topic subscribes to: the default partition and "*".
const std::vector<std::string>& PerDroneReaderPartitions();

// Whether a sample may come from a writer publishing in `writer_partitions`:
// its key's DronePartition must be one of them, literally (a writer in the
// pattern "*" speaks for nobody), and a Gradient's agent_id must be its
// (world, drone)'s. A writer in the default partition (none) passes unless
// `partition_required` (a secure process: every legitimate writer has one).
// Kinds that are not per drone always pass. On false, `why` names the key
// and the partitions.
bool KeyMatchesPartition(const ActionMsg& m, const std::vector<std::string>& writer_partitions,
                         bool partition_required, std::string* why);
bool KeyMatchesPartition(const MapDeltaMsg& m, const std::vector<std::string>& writer_partitions,
                         bool partition_required, std::string* why);
bool KeyMatchesPartition(const GradientMsg& m, const std::vector<std::string>& writer_partitions,
                         bool partition_required, std::string* why);
template <class T>
bool KeyMatchesPartition(const T&, const std::vector<std::string>&, bool, std::string*) {
  return true;
}

}  // namespace uavloc::bus
