// Fast DDS process-wide setup shared by the backend's files (fastdds_common.h):
// the one return-code mapping, the XML profiles, the security properties.
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <mutex>

#include "common/bus/dds_config.h"
#include "common/bus/fastdds/fastdds_common.h"
#include "common/bus/security.h"

namespace uavloc::bus::fastdds_backend {

// The one mapping of Fast DDS return codes to project errors.
BusError FromVendor(const ReturnCode_t& rc) {
  switch (rc()) {
    case ReturnCode_t::RETCODE_OK:
      return BusError::kOk;
    case ReturnCode_t::RETCODE_UNSUPPORTED:
      return BusError::kUnsupported;
    case ReturnCode_t::RETCODE_BAD_PARAMETER:
      return BusError::kBadParameter;
    case ReturnCode_t::RETCODE_PRECONDITION_NOT_MET:
      return BusError::kPreconditionNotMet;
    case ReturnCode_t::RETCODE_OUT_OF_RESOURCES:
      return BusError::kOutOfResources;
    case ReturnCode_t::RETCODE_NOT_ENABLED:
      return BusError::kNotEnabled;
    case ReturnCode_t::RETCODE_IMMUTABLE_POLICY:
      return BusError::kImmutablePolicy;
    case ReturnCode_t::RETCODE_INCONSISTENT_POLICY:
      return BusError::kInconsistentPolicy;
    case ReturnCode_t::RETCODE_ALREADY_DELETED:
      return BusError::kAlreadyDeleted;
    case ReturnCode_t::RETCODE_TIMEOUT:
      return BusError::kTimeout;
    case ReturnCode_t::RETCODE_NO_DATA:
      return BusError::kNoData;
    case ReturnCode_t::RETCODE_ILLEGAL_OPERATION:
      return BusError::kIllegalOperation;
    default:
      return BusError::kError;
  }
}

// Loads the XML profiles once per process, before any default QoS is read
// (DDS_NOTES: otherwise the XML is silently ignored).
void LoadProfilesOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    dds::DomainParticipantFactory* f = dds::DomainParticipantFactory::get_instance();
    if (!EnvSet("FASTRTPS_DEFAULT_PROFILES_FILE")) {
      const std::string path = FindDdsConfigFile("fastdds_profile.xml");
      if (path.empty()) {
        std::fprintf(stderr,
                     "uavloc bus: deploy/dds/fastdds_profile.xml not found; Fast DDS "
                     "defaults (small socket buffers and SHM segment) are slow for 1 MB samples\n");
      } else if (FromVendor(f->load_XML_profiles_file(path)) != BusError::kOk) {
        std::fprintf(stderr, "uavloc bus: Fast DDS could not load %s; using its defaults\n",
                     path.c_str());
      }
    }
    f->load_profiles();  // reads FASTRTPS_DEFAULT_PROFILES_FILE when set
  });
}

// DDS Security with the builtin plugins (authentication PKI-DH, access control
// Access-Permissions, crypto AES-GCM-GMAC) from the checked files (security.h).
void AddSecurityProperties(const SecurityFiles& sec, dds::DomainParticipantQos* qos) {
  auto& p = qos->properties().properties();
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back(auth + "identity_ca", "file://" + sec.identity_ca);
  p.emplace_back(auth + "identity_certificate", "file://" + sec.certificate);
  p.emplace_back(auth + "private_key", "file://" + sec.private_key);
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back(access + "permissions_ca", "file://" + sec.permissions_ca);
  p.emplace_back(access + "governance", "file://" + sec.governance);
  p.emplace_back(access + "permissions", "file://" + sec.permissions);
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace uavloc::bus::fastdds_backend
