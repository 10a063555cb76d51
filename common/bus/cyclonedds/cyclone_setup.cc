// Cyclone DDS setup shared by the backend's files (cyclone_common.h): the one
// return-code mapping, the domains made from our XML, QoS and security properties.
#include <cstdio>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/bus/cyclonedds/cyclone_common.h"
#include "common/bus/dds_config.h"
#include "common/bus/security.h"

namespace uavloc::bus::cyclone_backend {

// The one mapping of Cyclone return codes to project errors (entity handles,
// which are positive, count as success).
BusError FromVendor(dds_return_t rc) {
  if (rc >= 0) return BusError::kOk;
  switch (rc) {
    case DDS_RETCODE_UNSUPPORTED:
      return BusError::kUnsupported;
    case DDS_RETCODE_BAD_PARAMETER:
      return BusError::kBadParameter;
    case DDS_RETCODE_PRECONDITION_NOT_MET:
      return BusError::kPreconditionNotMet;
    case DDS_RETCODE_OUT_OF_RESOURCES:
      return BusError::kOutOfResources;
    case DDS_RETCODE_NOT_ENABLED:
      return BusError::kNotEnabled;
    case DDS_RETCODE_IMMUTABLE_POLICY:
      return BusError::kImmutablePolicy;
    case DDS_RETCODE_INCONSISTENT_POLICY:
      return BusError::kInconsistentPolicy;
    case DDS_RETCODE_ALREADY_DELETED:
      return BusError::kAlreadyDeleted;
    case DDS_RETCODE_TIMEOUT:
      return BusError::kTimeout;
    case DDS_RETCODE_NO_DATA:
      return BusError::kNoData;
    case DDS_RETCODE_ILLEGAL_OPERATION:
      return BusError::kIllegalOperation;
    default:
      return BusError::kError;
  }
}

dds_entity_t Check(dds_entity_t rc, const std::string& what) {
  if (FromVendor(rc) == BusError::kOk) return rc;
  // DDS_RETCODE_NOT_ALLOWED_BY_SECURITY: access control refused this endpoint.
  const auto& sec = ProcessSecurity();
  if (rc == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY && sec)
    throw std::runtime_error("Cyclone DDS: " + what + " not allowed by security (not granted by " +
                             sec->permissions + ")");
  throw std::runtime_error("Cyclone DDS: " + what + " failed: " + BusErrorName(FromVendor(rc)));
}

// Explicitly created domains (with our XML), shared by all buses of an id.
namespace {
class Domains {
 public:
  // True if the caller holds a reference it must Release().
  static bool Acquire(int id) {
    std::lock_guard<std::mutex> lock(mu_);
    if (EnvSet("CYCLONEDDS_URI")) return false;  // Cyclone reads it when it creates the domain
    auto it = domains_.find(id);
    if (it != domains_.end()) {
      ++it->second.refs;
      return true;
    }
    const std::string path = FindDdsConfigFile("cyclonedds.xml");
    if (path.empty()) {
      std::fprintf(stderr, "uavloc bus: deploy/dds/cyclonedds.xml not found; Cyclone defaults\n");
      return false;
    }
    const dds_entity_t d = dds_create_domain(dds_domainid_t(id), ("file://" + path).c_str());
    if (FromVendor(d) == BusError::kPreconditionNotMet) return false;  // exists already (not ours)
    Check(d, "dds_create_domain(" + std::to_string(id) + ", " + path + ")");
    domains_[id] = {d, 1};
    return true;
  }
  static void Release(int id) {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = domains_.find(id);
    if (it == domains_.end() || --it->second.refs > 0) return;
    dds_delete(it->second.handle);
    domains_.erase(it);
  }

 private:
  struct Entry {
    dds_entity_t handle;
    int refs;
  };
  static inline std::mutex mu_;
  static inline std::map<int, Entry> domains_;
};
}  // namespace

bool AcquireDomain(int id) { return Domains::Acquire(id); }
void ReleaseDomain(int id) { Domains::Release(id); }

QosPtr MakeQos(const QosProfile& p) {
  QosPtr q(dds_create_qos(), &dds_delete_qos);
  dds_qset_reliability(q.get(),
                       p.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                               : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_SECS(1));
  dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, p.depth);
  if (p.durability == Durability::kTransientLocal) {
    dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
    // Without this a late joiner gets only the last sample (DDS_NOTES).
    dds_qset_durability_service(q.get(), 0, DDS_HISTORY_KEEP_LAST, p.depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
  }
  return q;
}

// DDS Security with Cyclone's builtin plugins (libdds_security_{auth,ac,crypto},
// found on the library path) from the checked files (security.h). Properties on
// the participant QoS take precedence over any <Security> in the XML.
void AddSecurityProperties(const SecurityFiles& sec, dds_qos_t* qos) {
  const std::pair<const char*, std::string> props[] = {
      {"dds.sec.auth.library.path", "dds_security_auth"},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.access.library.path", "dds_security_ac"},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.crypto.library.path", "dds_security_crypto"},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
      {"dds.sec.auth.identity_ca", "file:" + sec.identity_ca},
      {"dds.sec.auth.identity_certificate", "file:" + sec.certificate},
      {"dds.sec.auth.private_key", "file:" + sec.private_key},
      {"dds.sec.access.permissions_ca", "file:" + sec.permissions_ca},
      {"dds.sec.access.governance", "file:" + sec.governance},
      {"dds.sec.access.permissions", "file:" + sec.permissions},
  };
  for (const auto& [k, v] : props) dds_qset_prop(qos, k, v.c_str());
  // Revoked identities (make_pki.sh --revoke): refused at authentication.
  if (!sec.crl.empty())
    dds_qset_prop(qos, "org.eclipse.cyclonedds.sec.auth.crl", ("file:" + sec.crl).c_str());
}

}  // namespace uavloc::bus::cyclone_backend
