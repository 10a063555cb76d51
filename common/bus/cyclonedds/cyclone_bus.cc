// Cyclone DDS 0.10 backend of the bus (bus.h). One participant per Bus, one
// topic per topics.h entry (created on first use), QoS from topics.h. The
// domain is created explicitly from deploy/dds/cyclonedds.xml unless
// CYCLONEDDS_URI is set (reference-counted per domain id: deleting a Cyclone
// domain deletes every participant in it). Listeners only bump the bus
// Notifier; HasData() asks a read condition. Vendor return codes become
// BusError in FromVendor() only; conversions live in cyclone_convert.h only.
#include <array>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "common/bus/backends.h"
#include "common/bus/cyclonedds/cyclone_convert.h"
#include "common/bus/dds_config.h"
#include "common/bus/notifier.h"
#include "common/bus/security.h"

namespace uavloc::bus {
namespace cyclone_backend {
namespace {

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

using QosPtr = std::unique_ptr<dds_qos_t, decltype(&dds_delete_qos)>;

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

// What a listener callback sees (arg). Owned by Core so that it outlives any
// callback still running while its endpoint is deleted.
struct ListenerState {
  std::shared_ptr<Notifier> notifier;
  std::atomic<int> matched{0};
};

void OnData(dds_entity_t, void* arg) { static_cast<ListenerState*>(arg)->notifier->Notify(); }
void OnPubMatched(dds_entity_t, const dds_publication_matched_status_t s, void* arg) {
  auto* st = static_cast<ListenerState*>(arg);
  st->matched.store(int(s.current_count));
  st->notifier->Notify();
}
void OnSubMatched(dds_entity_t, const dds_subscription_matched_status_t s, void* arg) {
  auto* st = static_cast<ListenerState*>(arg);
  st->matched.store(int(s.current_count));
  st->notifier->Notify();
}

struct Core {
  int domain_id = 0;
  bool domain_ref = false;
  dds_entity_t participant = 0;
  std::mutex mu;  // guards topics and listeners
  std::array<dds_entity_t, kNumTopics> topics{};
  std::vector<std::unique_ptr<ListenerState>> listeners;

  ~Core() {
    if (participant > 0) dds_delete(participant);  // and everything in it; joins its threads
    if (domain_ref) Domains::Release(domain_id);
  }
  dds_entity_t TopicFor(const TopicSpec& spec, const dds_topic_descriptor_t* desc) {
    std::lock_guard<std::mutex> lock(mu);
    dds_entity_t& t = topics[static_cast<int>(spec.topic)];
    if (t <= 0)
      t = Check(dds_create_topic(participant, desc, spec.name, nullptr, nullptr),
                std::string("dds_create_topic ") + spec.name);
    return t;
  }
  // A listener that forwards to `state` for the given callbacks.
  ListenerState* NewState(std::shared_ptr<Notifier> n) {
    std::lock_guard<std::mutex> lock(mu);
    listeners.push_back(std::make_unique<ListenerState>());
    listeners.back()->notifier = std::move(n);
    return listeners.back().get();
  }
};

template <class T>
class CycloneWriter final : public TopicWriter<T> {
 public:
  CycloneWriter(const TopicSpec& spec, std::shared_ptr<Notifier> notifier,
                std::shared_ptr<Core> core)
      : TopicWriter<T>(spec, notifier), core_(std::move(core)), state_(core_->NewState(notifier)) {
    const dds_entity_t topic = core_->TopicFor(spec, Traits<T>::Desc());
    QosPtr qos = MakeQos(spec.qos);
    dds_listener_t* l = dds_create_listener(state_);
    dds_lset_publication_matched(l, &OnPubMatched);
    writer_ = dds_create_writer(core_->participant, topic, qos.get(), l);
    dds_delete_listener(l);
    Check(writer_, std::string("dds_create_writer on ") + spec.name);
  }
  ~CycloneWriter() override { dds_delete(writer_); }

  bool WriteUnchecked(const T& msg) override {
    std::lock_guard<std::mutex> lock(mu_);
    typename Traits<T>::Wire wire{};
    Traits<T>::ToWire(msg, &scratch_, &wire);
    const BusError e = FromVendor(dds_write(writer_, &wire));
    if (e == BusError::kOk) return true;
    if (this->failed_.fetch_add(1) == 0)
      std::fprintf(stderr,
                   "uavloc bus: Cyclone write on %s failed: %s (further failures counted)\n",
                   this->spec_.name, BusErrorName(e));
    return false;
  }
  int Matched() const override { return state_->matched.load(); }

 private:
  std::shared_ptr<Core> core_;
  ListenerState* state_;
  dds_entity_t writer_ = 0;
  std::mutex mu_;  // guards scratch_
  typename Traits<T>::Scratch scratch_;
};

template <class T>
class CycloneReader final : public TopicReader<T> {
 public:
  CycloneReader(const TopicSpec& spec, std::shared_ptr<Notifier> notifier,
                std::shared_ptr<Core> core)
      : TopicReader<T>(spec, notifier),
        core_(std::move(core)),
        state_(core_->NewState(notifier)),
        where_(std::string("cyclonedds reader ") + spec.name) {
    const dds_entity_t topic = core_->TopicFor(spec, Traits<T>::Desc());
    QosPtr qos = MakeQos(spec.qos);
    dds_listener_t* l = dds_create_listener(state_);
    dds_lset_data_available(l, &OnData);
    dds_lset_subscription_matched(l, &OnSubMatched);
    reader_ = dds_create_reader(core_->participant, topic, qos.get(), l);
    dds_delete_listener(l);
    Check(reader_, std::string("dds_create_reader on ") + spec.name);
    any_ = Check(dds_create_readcondition(reader_, DDS_ANY_STATE), "dds_create_readcondition");
  }
  ~CycloneReader() override { dds_delete(reader_); }  // deletes the read condition too

  bool HasData() const override { return dds_triggered(any_) > 0; }
  int Matched() const override { return state_->matched.load(); }

  int Take(std::vector<T>* out, int max) override {
    std::lock_guard<std::mutex> lock(mu_);
    constexpr int kChunk = 64;
    int n = 0;
    while (n < max) {
      const int want = std::min(kChunk, max - n);
      loans_.fill(nullptr);
      const dds_return_t got =
          dds_take(reader_, loans_.data(), infos_.data(), size_t(want), uint32_t(want));
      if (FromVendor(got) != BusError::kOk || got == 0) break;
      for (int k = 0; k < got; ++k) {
        if (!infos_[size_t(k)].valid_data) continue;  // dispose / unregister notices
        if (int(out->size()) <= n) out->resize(size_t(n) + 1);
        Traits<T>::FromWire(*static_cast<const typename Traits<T>::Wire*>(loans_[size_t(k)]),
                            &(*out)[size_t(n)]);
        if (this->Accept((*out)[size_t(n)], where_.c_str())) ++n;
      }
      dds_return_loan(reader_, loans_.data(), got);
      if (got < want) break;
    }
    out->resize(size_t(n));
    return n;
  }

 private:
  std::shared_ptr<Core> core_;
  ListenerState* state_;
  std::string where_;
  dds_entity_t reader_ = 0;
  dds_entity_t any_ = 0;  // read condition: any sample present
  std::mutex mu_;         // guards the loan arrays
  std::array<void*, 64> loans_{};
  std::array<dds_sample_info_t, 64> infos_{};
};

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
}

class CycloneBus final : public Bus {
 public:
  CycloneBus(int domain_id, const std::string& name)
      : Bus(proto::CYCLONEDDS, domain_id, name), core_(std::make_shared<Core>()) {
    core_->domain_id = domain_id;
    core_->domain_ref = Domains::Acquire(domain_id);
    QosPtr qos(dds_create_qos(), &dds_delete_qos);
    dds_qset_entity_name(qos.get(), name.c_str());
    const std::optional<SecurityFiles>& sec = ProcessSecurity();
    if (sec) AddSecurityProperties(*sec, qos.get());
    const dds_entity_t p = dds_create_participant(dds_domainid_t(domain_id), qos.get(), nullptr);
    if (sec && FromVendor(p) != BusError::kOk)  // never an insecure participant instead
      throw std::runtime_error("Cyclone DDS: dds_create_participant(domain " +
                               std::to_string(domain_id) + ") refused the security files of '" +
                               sec->identity + "' in " + sec->dir + ": " +
                               BusErrorName(FromVendor(p)) + " (the plugin's reason is logged above)");
    core_->participant = Check(p, "dds_create_participant(domain " + std::to_string(domain_id) + ")");
  }

 protected:
  std::unique_ptr<Endpoint> NewWriter(const TopicSpec& spec) override {
    return VisitKind(spec.kind, [&]<class T>(Tag<T>) -> std::unique_ptr<Endpoint> {
      return std::make_unique<CycloneWriter<T>>(spec, notifier(), core_);
    });
  }
  std::unique_ptr<Endpoint> NewReader(const TopicSpec& spec) override {
    return VisitKind(spec.kind, [&]<class T>(Tag<T>) -> std::unique_ptr<Endpoint> {
      return std::make_unique<CycloneReader<T>>(spec, notifier(), core_);
    });
  }

 private:
  std::shared_ptr<Core> core_;
};

}  // namespace
}  // namespace cyclone_backend

std::unique_ptr<Bus> MakeCycloneDdsBus(int domain_id, const std::string& name) {
  return std::make_unique<cyclone_backend::CycloneBus>(domain_id, name);
}

}  // namespace uavloc::bus
