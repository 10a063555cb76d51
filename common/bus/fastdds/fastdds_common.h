// Internals shared by the Fast DDS backend's files (fastdds_bus.cc, the bus;
// fastdds_raw.cc, the raw test writer; fastdds_setup.cc, process-wide setup).
// Vendor headers: include only from common/bus/fastdds/.
#pragma once

#include <fastrtps/types/TypesBase.h>

#include <algorithm>
#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "common/bus/bus.h"
#include "common/bus/security.h"

namespace uavloc::bus::fastdds_backend {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

// The one mapping of Fast DDS return codes to project errors (fastdds_bus.cc).
BusError FromVendor(const ReturnCode_t& rc);

// Loads deploy/dds/fastdds_profile.xml (or the user's file) once per process,
// before any default QoS is read (fastdds_bus.cc).
void LoadProfilesOnce();

// DDS Security with the builtin plugins from the checked files (fastdds_setup.cc).
void AddSecurityProperties(const SecurityFiles& sec, dds::DomainParticipantQos* qos);

// topics.h QoS onto a DataWriterQos / DataReaderQos.
template <class Q>
inline void ApplyQos(const TopicSpec& spec, Q* q) {
  const QosProfile& p = spec.qos;
  q->reliability().kind = p.reliability == Reliability::kReliable
                              ? dds::RELIABLE_RELIABILITY_QOS
                              : dds::BEST_EFFORT_RELIABILITY_QOS;
  q->durability().kind = p.durability == Durability::kTransientLocal
                             ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                             : dds::VOLATILE_DURABILITY_QOS;
  q->history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q->history().depth = p.depth;
  // Room for every (world, drone) instance; the default of 10 instances is too few.
  const int instances = IsKeyed(spec.kind) ? 1024 : 1;
  q->resource_limits().max_instances = instances;
  q->resource_limits().max_samples_per_instance = p.depth;
  q->resource_limits().max_samples = p.depth * instances;
  q->resource_limits().allocated_samples = std::min(p.depth * instances, 64);
}

}  // namespace uavloc::bus::fastdds_backend
