// Factories of the three backends (internal to common/bus; node code calls
// MakeBus). The vendor ones exist only when UAVLOC_WITH_DDS is on.
#pragma once

#include <memory>
#include <string>

#include "common/bus/bus.h"

namespace uavloc::bus {

std::unique_ptr<Bus> MakeInprocBus(int domain_id, const std::string& name);
std::unique_ptr<Bus> MakeFastDdsBus(int domain_id, const std::string& name);
std::unique_ptr<Bus> MakeCycloneDdsBus(int domain_id, const std::string& name);

}  // namespace uavloc::bus
