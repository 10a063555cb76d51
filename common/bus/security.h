// DDS Security files of this process (docs/security.md, DESIGN §7 "Trust"). A
// PKI directory made by deploy/security/make_pki.sh holds, for every process
// NAME (trainer, worldW, agentW.D):
//   identity_ca.pem, permissions_ca.pem, governance.p7s       shared by the swarm
//   NAME/identity.pem, NAME/identity.key, NAME/permissions.p7s  this process only
// The files are checked here, with OpenSSL, before any vendor sees them, so that
// a missing, expired, tampered or mismatched file stops the process with one
// error naming the file and what is wrong (the vendors would log a few lines
// and fail, or hang in handshakes). No vendor header here.
//
// Thread safety: SetProcessSecurity() is called once, before the first MakeBus
// (tools/cmd_nodes.cc does it before building a node); ProcessSecurity() may
// then be read from any thread.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace uavloc::bus {

// Absolute paths of one process's security files, all checked.
struct SecurityFiles {
  std::string identity;        // e.g. "agent0.1": the certificate's CN
  std::string dir;             // the PKI directory
  std::string identity_ca;     // DIR/identity_ca.pem
  std::string permissions_ca;  // DIR/permissions_ca.pem
  std::string governance;      // DIR/governance.p7s (signed by the permissions CA)
  std::string certificate;     // DIR/NAME/identity.pem (issued by the identity CA)
  std::string private_key;     // DIR/NAME/identity.key (mode 0600, matches the certificate)
  std::string permissions;     // DIR/NAME/permissions.p7s (signed, for CN=NAME, in validity)
  std::string crl;             // DIR/identity_crl.pem if present (make_pki.sh --revoke), checked
  int64_t certificate_not_after = 0;  // the certificate's expiry, Unix seconds
  std::string governance_xml, permissions_xml;  // their verified contents
};

// Checks the files of identity `name` in `dir` and returns their paths. Throws
// std::runtime_error "security: FILE: what is wrong" for the first problem:
// missing or unreadable; a private key readable by group / others; a
// certificate not yet valid, expired or not issued by identity_ca.pem; a key
// that does not match the certificate; a certificate of another identity; a
// governance or permissions document whose signature does not verify against
// permissions_ca.pem (tampered, or signed by another CA); permissions for
// another subject or outside their validity; a revocation list
// (identity_crl.pem, optional) not signed by the identity CA or expired, or
// one that revokes this very certificate.
SecurityFiles CheckSecurityFiles(const std::string& dir, const std::string& name);

// Throws (naming the file) unless both the governance and the permissions have
// a rule for `domain_id`. Fast DDS 2.9 creates a participant on a domain its
// governance does not cover without any error (Cyclone refuses): hence this check.
void CheckSecurityDomain(const SecurityFiles& files, int domain_id);

// The process-wide setting the DDS backends of MakeBus use: every participant
// this process creates afterwards is secure with these files (none = insecure,
// the default). Throws as CheckSecurityFiles.
void SetProcessSecurity(const std::string& dir, const std::string& name);
const std::optional<SecurityFiles>& ProcessSecurity();

}  // namespace uavloc::bus
