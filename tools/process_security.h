// DDS Security for a uavloc process (docs/security.md): with
// security.enabled, the process loads the identity deploy/security/make_pki.sh
// made for it before any participant exists. Nodes use the name of their role
// and ids (trainer, world0, agent0.1); the operator tools use `monitor`
// (uavloc status, watch: read-only) and `ctl` (uavloc ctl).
#pragma once

#include <string>
#include <vector>

#include "common/proto/config.pb.h"

namespace uavloc::cli {

// Does nothing unless `resolved` (the config after --set and --vendor) has
// security.enabled. Throws std::invalid_argument naming the flag when
// --vendor disagrees with the file's topology.vendor: a secure run uses one
// vendor (Fast DDS 2.9 and Cyclone DDS 0.10 fail secure handshakes when Fast
// DDS initiates — a hang, not an error, so it is refused here), and when the
// identity's files are missing or unreadable (common/bus/security.h).
void EnableSecurity(const std::string& config_path, const std::vector<std::string>& sets,
                    const std::string& vendor_flag, const proto::Config& resolved,
                    const std::string& identity);

}  // namespace uavloc::cli
