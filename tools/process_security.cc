#include "tools/process_security.h"

#include <stdexcept>

#include "common/bus/bus.h"
#include "common/bus/security.h"
#include "common/config.h"

namespace uavloc::cli {

void EnableSecurity(const std::string& config_path, const std::vector<std::string>& sets,
                    const std::string& vendor_flag, const proto::Config& resolved,
                    const std::string& identity) {
  if (!resolved.security().enabled()) return;
  const proto::Config file_config = LoadConfig(config_path, sets);
  if (file_config.topology().vendor() != resolved.topology().vendor())
    throw std::invalid_argument(
        "--vendor " + vendor_flag + " disagrees with topology.vendor " +
        proto::Vendor_Name(file_config.topology().vendor()) + " of " + config_path +
        ": a secure run uses one vendor for every process (Fast DDS 2.9 and Cyclone DDS 0.10 "
        "fail secure handshakes when Fast DDS initiates; docs/security.md). Set topology.vendor "
        "instead, e.g. --set topology.vendor=" + bus::VendorName(resolved.topology().vendor()));
  bus::SetProcessSecurity(resolved.security().dir(), identity);
}

}  // namespace uavloc::cli
