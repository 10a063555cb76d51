// Checks of the DDS Security files (security.h) with OpenSSL, the library both
// vendors' plugins use: what they would refuse is refused here first, with the
// file named. Each check throws on the first problem it finds.
#include "common/bus/security.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace uavloc::bus {
namespace {

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using Crl = std::unique_ptr<X509_CRL, Deleter<X509_CRL, X509_CRL_free>>;

[[noreturn]] void Fail(const std::string& file, const std::string& what) {
  ERR_clear_error();
  throw std::runtime_error("security: " + file + ": " + what);
}

// The OpenSSL reason of the last failure, for the error line.
std::string OpenSslReason() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return std::string(" (") + buf + ")";
}

Bio OpenFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    Fail(path, "missing (deploy/security/make_pki.sh makes it)");
  Bio bio(BIO_new_file(path.c_str(), "r"));
  if (!bio) Fail(path, "cannot be read" + OpenSslReason());
  return bio;
}

std::string Time(const ASN1_TIME* t) {
  Bio mem(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(mem.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(mem.get(), &data);
  return std::string(data, size_t(n));
}

Cert LoadCertificate(const std::string& path) {
  Bio bio = OpenFile(path);
  Cert cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) Fail(path, "not a PEM certificate" + OpenSslReason());
  if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) > 0)
    Fail(path, "certificate not valid before " + Time(X509_get0_notBefore(cert.get())));
  if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) < 0)
    Fail(path, "certificate expired on " + Time(X509_get0_notAfter(cert.get())));
  return cert;
}

Store StoreOf(X509* ca) {
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  return store;
}

std::string CommonName(X509* cert) {
  char cn[256] = {0};
  if (X509_NAME_get_text_by_NID(X509_get_subject_name(cert), NID_commonName, cn, sizeof cn) < 0)
    return "";
  return cn;
}

// The signed content of an S/MIME document (`openssl smime -sign -text`) whose
// signer chains to `ca`.
std::string VerifySigned(const std::string& path, X509* ca, const std::string& ca_path) {
  Bio bio = OpenFile(path);
  BIO* content = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(bio.get(), &content));
  Bio content_owner(content);
  if (!p7) Fail(path, "not an S/MIME signed document" + OpenSslReason());
  Store store = StoreOf(ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1)
    Fail(path, "signature does not verify against " + ca_path +
                   " (tampered, or signed by another CA)" + OpenSslReason());
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, size_t(n));
}

// Text between <tag> and </tag>, trimmed; "" if absent.
std::string Element(const std::string& xml, const std::string& tag) {
  const auto a = xml.find("<" + tag + ">");
  if (a == std::string::npos) return "";
  const auto from = a + tag.size() + 2;
  const auto b = xml.find("</" + tag + ">", from);
  if (b == std::string::npos) return "";
  std::string s = xml.substr(from, b - from);
  const auto first = s.find_first_not_of(" \t\r\n"), last = s.find_last_not_of(" \t\r\n");
  return first == std::string::npos ? "" : s.substr(first, last - first + 1);
}

std::string WithoutSpaces(std::string s) {
  std::erase_if(s, [](char c) { return c == ' ' || c == '\t'; });
  return s;
}

// "YYYY-MM-DDTHH:MM:SS" (UTC, the DDS Security permissions format) -> time_t.
bool ParseUtc(const std::string& s, std::time_t* out) {
  std::tm tm{};
  std::istringstream in(s);
  in >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  if (in.fail()) return false;
  *out = timegm(&tm);
  return true;
}

void CheckPermissions(const std::string& path, const std::string& xml, X509* cert) {
  Bio mem(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(mem.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  // Length first, in its own statement: as two arguments of one call the order
  // is unspecified, and aarch64's GCC read `data` before BIO_get_mem_data set it.
  char* data = nullptr;
  const long length = BIO_get_mem_data(mem.get(), &data);
  const std::string subject(data, size_t(length));
  const std::string granted = Element(xml, "subject_name");
  if (WithoutSpaces(granted) != WithoutSpaces(subject))
    Fail(path, "grants subject '" + granted + "', but the certificate's subject is '" + subject +
                   "' (permissions of another identity)");
  std::time_t not_before = 0, not_after = 0;
  const std::string nb = Element(xml, "not_before"), na = Element(xml, "not_after");
  if (!ParseUtc(nb, &not_before) || !ParseUtc(na, &not_after))
    Fail(path, "no validity (not_before / not_after as YYYY-MM-DDTHH:MM:SS)");
  const std::time_t now = std::time(nullptr);
  if (now < not_before) Fail(path, "permissions not valid before " + nb + " UTC");
  if (now > not_after) Fail(path, "permissions expired on " + na + " UTC");
}

// The swarm's revocation list (make_pki.sh --revoke): Cyclone DDS refuses the
// certificates it lists. It must be the identity CA's and current (an
// expired list would make the plugin refuse everyone), and a revoked process
// stops here with its own certificate named rather than hang in handshakes.
void CheckRevocation(const std::string& path, X509* identity_ca, const std::string& ca_path,
                     X509* cert, const std::string& cert_path) {
  Bio bio = OpenFile(path);
  const Crl crl(PEM_read_bio_X509_CRL(bio.get(), nullptr, nullptr, nullptr));
  if (!crl) Fail(path, "not a PEM revocation list" + OpenSslReason());
  const Key ca_key(X509_get_pubkey(identity_ca));
  if (!ca_key || X509_CRL_verify(crl.get(), ca_key.get()) != 1)
    Fail(path, "not signed by " + ca_path + OpenSslReason());
  const ASN1_TIME* next = X509_CRL_get0_nextUpdate(crl.get());
  if (next != nullptr && X509_cmp_current_time(next) < 0)
    Fail(path, "expired on " + Time(next) + ": renew it with make_pki.sh DIR --revoke NAME");
  X509_REVOKED* entry = nullptr;
  if (X509_CRL_get0_by_cert(crl.get(), &entry, cert) == 1)
    Fail(cert_path, "revoked by " + path + " (make_pki.sh --revoke)");
}

// Unix seconds of an ASN1 time (0 if unreadable).
int64_t UnixTime(const ASN1_TIME* t) {
  std::tm tm{};
  if (ASN1_TIME_to_tm(t, &tm) != 1) return 0;
  return int64_t(timegm(&tm));
}

std::optional<SecurityFiles>& Setting() {
  static std::optional<SecurityFiles> setting;
  return setting;
}

}  // namespace

SecurityFiles CheckSecurityFiles(const std::string& dir_in, const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (dir_in.empty() || !fs::is_directory(dir_in, ec))
    throw std::runtime_error("security: " + dir_in +
                             ": not a directory (make one with deploy/security/make_pki.sh)");
  const fs::path dir = fs::absolute(dir_in, ec);
  SecurityFiles f;
  f.identity = name;
  f.dir = dir.string();
  f.identity_ca = (dir / "identity_ca.pem").string();
  f.permissions_ca = (dir / "permissions_ca.pem").string();
  f.governance = (dir / "governance.p7s").string();
  f.certificate = (dir / name / "identity.pem").string();
  f.private_key = (dir / name / "identity.key").string();
  f.permissions = (dir / name / "permissions.p7s").string();
  if (!fs::is_directory(dir / name, ec))
    throw std::runtime_error("security: " + (dir / name).string() + ": missing: no identity '" +
                             name + "' in this PKI (make_pki.sh makes one per process of the "
                             "config's topology)");

  const Cert identity_ca = LoadCertificate(f.identity_ca);
  const Cert permissions_ca = LoadCertificate(f.permissions_ca);
  VerifySigned(f.governance, permissions_ca.get(), f.permissions_ca);

  const Cert cert = LoadCertificate(f.certificate);
  {
    Store store = StoreOf(identity_ca.get());
    StoreCtx ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    if (X509_verify_cert(ctx.get()) != 1)
      Fail(f.certificate, std::string("not issued by ") + f.identity_ca + " (" +
                              X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) +
                              ")");
  }
  if (CommonName(cert.get()) != name)
    Fail(f.certificate, "is the certificate of '" + CommonName(cert.get()) + "', not of '" + name +
                            "'");
  f.certificate_not_after = UnixTime(X509_get0_notAfter(cert.get()));
  if (fs::exists(dir / "identity_crl.pem", ec)) {
    f.crl = (dir / "identity_crl.pem").string();
    CheckRevocation(f.crl, identity_ca.get(), f.identity_ca, cert.get(), f.certificate);
  }

  struct stat st{};
  if (stat(f.private_key.c_str(), &st) == 0 && (st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", unsigned(st.st_mode & 07777));
    Fail(f.private_key, std::string("private key readable by group or others (mode ") + mode +
                            "); chmod 600 it");
  }
  Bio key_bio = OpenFile(f.private_key);
  const Key key(PEM_read_bio_PrivateKey(key_bio.get(), nullptr, nullptr, nullptr));
  if (!key) Fail(f.private_key, "not a PEM private key" + OpenSslReason());
  if (X509_check_private_key(cert.get(), key.get()) != 1)
    Fail(f.private_key, "does not match the certificate " + f.certificate);

  f.governance_xml = VerifySigned(f.governance, permissions_ca.get(), f.permissions_ca);
  f.permissions_xml = VerifySigned(f.permissions, permissions_ca.get(), f.permissions_ca);
  CheckPermissions(f.permissions, f.permissions_xml, cert.get());
  return f;
}

namespace {

// True if a <domains> list of `xml` (ids and id ranges, DDS Security 1.1 form)
// contains `id`; *lists gets what the lists name, for the error line.
bool CoversDomain(const std::string& xml, int id, std::string* lists) {
  size_t at = 0;
  bool found = false;
  while ((at = xml.find("<domains>", at)) != std::string::npos) {
    const size_t end = xml.find("</domains>", at);
    if (end == std::string::npos) break;
    const std::string list = xml.substr(at, end - at);
    at = end;
    for (size_t i = 0; (i = list.find('<', i)) != std::string::npos; ++i) {
      if (list.compare(i, 4, "<id>") == 0) {
        const int v = std::atoi(list.c_str() + i + 4);
        *lists += (lists->empty() ? "" : ", ") + std::to_string(v);
        found = found || v == id;
      } else if (list.compare(i, 10, "<id_range>") == 0) {
        const size_t close = list.find("</id_range>", i);
        const std::string r = list.substr(i, close == std::string::npos ? close : close - i);
        const std::string lo_s = Element(r, "min"), hi_s = Element(r, "max");
        const int lo = std::atoi(lo_s.c_str());
        const int hi = hi_s.empty() ? 1 << 30 : std::atoi(hi_s.c_str());
        *lists += (lists->empty() ? "" : ", ") + lo_s + ".." + hi_s;
        found = found || (id >= lo && id <= hi);
      }
    }
  }
  return found;
}

}  // namespace

void CheckSecurityDomain(const SecurityFiles& f, int domain_id) {
  for (const auto& [file, xml] : {std::pair{&f.governance, &f.governance_xml},
                                  std::pair{&f.permissions, &f.permissions_xml}}) {
    std::string lists;
    if (!CoversDomain(*xml, domain_id, &lists))
      throw std::runtime_error("security: " + *file + ": no rule for domain " +
                               std::to_string(domain_id) + " (its rules name domains " +
                               (lists.empty() ? "none" : lists) + ")");
  }
}

void SetProcessSecurity(const std::string& dir, const std::string& name) {
  Setting() = CheckSecurityFiles(dir, name);
}

const std::optional<SecurityFiles>& ProcessSecurity() { return Setting(); }

}  // namespace uavloc::bus
