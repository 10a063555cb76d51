// Internals shared by the Cyclone DDS backend's files (cyclone_bus.cc, the bus;
// cyclone_setup.cc, their implementation). Vendor headers: include only from
// common/bus/cyclonedds/.
#pragma once

#include <dds/dds.h>

#include <memory>
#include <string>

#include "common/bus/bus.h"
#include "common/bus/security.h"

namespace uavloc::bus::cyclone_backend {

// The one mapping of Cyclone return codes to project errors (entity handles,
// which are positive, count as success).
BusError FromVendor(dds_return_t rc);
// `rc` if it is a handle; else throws std::runtime_error naming `what` (and,
// with DDS Security on, the permissions that did not grant it).
dds_entity_t Check(dds_entity_t rc, const std::string& what);

// Explicitly created domains (with deploy/dds/cyclonedds.xml), shared by all
// buses of an id. Acquire: true if the caller holds a reference it must Release.
bool AcquireDomain(int id);
void ReleaseDomain(int id);

using QosPtr = std::unique_ptr<dds_qos_t, decltype(&dds_delete_qos)>;
// topics.h QoS as a Cyclone QoS.
QosPtr MakeQos(const QosProfile& p);

// DDS Security with Cyclone's builtin plugins (libdds_security_{auth,ac,crypto},
// found on the library path) from the checked files (security.h). Properties on
// the participant QoS take precedence over any <Security> in the XML.
void AddSecurityProperties(const SecurityFiles& sec, dds_qos_t* qos);

}  // namespace uavloc::bus::cyclone_backend
