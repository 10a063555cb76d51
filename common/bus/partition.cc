#include "common/bus/partition.h"

#include <algorithm>

#include "common/bus/validate.h"

namespace uavloc::bus {
namespace {

std::string Joined(const std::vector<std::string>& partitions) {
  if (partitions.empty()) return "the default partition";
  std::string s = "partition";
  if (partitions.size() > 1) s += "s";
  for (size_t i = 0; i < partitions.size(); ++i) s += (i ? ", '" : " '") + partitions[i] + "'";
  return s;
}

bool Matches(int world_id, int drone_id, const std::vector<std::string>& writer_partitions,
             bool partition_required, std::string* why) {
  if (writer_partitions.empty() && !partition_required) return true;
  const std::string own = DronePartition(world_id, drone_id);
  if (std::find(writer_partitions.begin(), writer_partitions.end(), own) !=
      writer_partitions.end())
    return true;
  if (why)
    *why = "key world " + std::to_string(world_id) + " drone " + std::to_string(drone_id) +
           " from a writer in " + Joined(writer_partitions) + " (allowed: only '" + own + "')";
  return false;
}

}  // namespace

std::string DronePartition(int world_id, int drone_id) {
  return "w" + std::to_string(world_id) + ".d" + std::to_string(drone_id);
}

const std::vector<std::string>& PerDroneReaderPartitions() {
  static const std::vector<std::string> kAll = {"", "*"};
  return kAll;
}

bool KeyMatchesPartition(const ActionMsg& m, const std::vector<std::string>& writer_partitions,
                         bool partition_required, std::string* why) {
  return Matches(m.world_id, m.drone_id, writer_partitions, partition_required, why);
}

bool KeyMatchesPartition(const MapDeltaMsg& m, const std::vector<std::string>& writer_partitions,
                         bool partition_required, std::string* why) {
  return Matches(m.world_id, m.drone_id, writer_partitions, partition_required, why);
}

bool KeyMatchesPartition(const GradientMsg& m, const std::vector<std::string>& writer_partitions,
                         bool partition_required, std::string* why) {
  // The trainer keys gradients by agent_id: it must be the partition's drone too.
  if (m.agent_id != m.world_id * kMaxDrones + m.drone_id &&
      (!writer_partitions.empty() || partition_required)) {
    if (why)
      *why = "agent_id " + std::to_string(m.agent_id) + " is not that of world " +
             std::to_string(m.world_id) + " drone " + std::to_string(m.drone_id);
    return false;
  }
  return Matches(m.world_id, m.drone_id, writer_partitions, partition_required, why);
}

}  // namespace uavloc::bus
