// Cyclone DDS 0.10 backend of the bus (bus.h). One participant per Bus, one
// topic per topics.h entry (created on first use), QoS from topics.h. The
// domain is created explicitly from deploy/dds/cyclonedds.xml unless
// CYCLONEDDS_URI is set (reference-counted per domain id: deleting a Cyclone
// domain deletes every participant in it). Listeners only bump the bus
// Notifier; HasData() asks a read condition. Vendor return codes become
// BusError in FromVendor() only (cyclone_setup.cc); conversions live in
// cyclone_convert.h only. Per-drone topics use partitions (partition.h).
#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "common/bus/backends.h"
#include "common/bus/cyclonedds/cyclone_common.h"
#include "common/bus/cyclonedds/cyclone_convert.h"
#include "common/bus/dds_config.h"
#include "common/bus/notifier.h"
#include "common/bus/security.h"

namespace uavloc::bus {
namespace cyclone_backend {
namespace {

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
    if (domain_ref) ReleaseDomain(domain_id);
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
                std::shared_ptr<Core> core, const std::string& partition)
      : TopicWriter<T>(spec, notifier), core_(std::move(core)), state_(core_->NewState(notifier)) {
    const dds_entity_t topic = core_->TopicFor(spec, Traits<T>::Desc());
    QosPtr qos = MakeQos(spec.qos);
    if (!partition.empty()) dds_qset_partition1(qos.get(), partition.c_str());
    dds_listener_t* l = dds_create_listener(state_);
    dds_lset_publication_matched(l, &OnPubMatched);
    writer_ = dds_create_writer(core_->participant, topic, qos.get(), l);
    dds_delete_listener(l);
    Check(writer_, std::string("dds_create_writer on ") + spec.name +
                       (partition.empty() ? "" : " in partition '" + partition + "'"));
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
    if (PerDrone(spec.topic)) {
      std::vector<const char*> names;
      for (const std::string& p : PerDroneReaderPartitions()) names.push_back(p.c_str());
      dds_qset_partition(qos.get(), uint32_t(names.size()), names.data());
    }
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
  int MatchedIn(const std::string& partition) const override {
    std::array<dds_instance_handle_t, 256> writers{};
    const dds_return_t got = dds_get_matched_publications(reader_, writers.data(), writers.size());
    if (FromVendor(got) != BusError::kOk) return 0;
    std::lock_guard<std::mutex> lock(mu_);
    int n = 0;
    for (dds_return_t i = 0; i < std::min<dds_return_t>(got, dds_return_t(writers.size())); ++i) {
      const std::vector<std::string>* names = PartitionsOf(writers[size_t(i)]);
      if (names && std::find(names->begin(), names->end(), partition) != names->end()) ++n;
    }
    return n;
  }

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
        const std::vector<std::string>* partitions =
            PerDrone(this->spec_.topic) ? PartitionsOf(infos_[size_t(k)].publication_handle)
                                        : nullptr;
        if (this->AcceptFrom((*out)[size_t(n)], where_.c_str(), partitions)) ++n;
      }
      dds_return_loan(reader_, loans_.data(), got);
      if (got < want) break;
    }
    out->resize(size_t(n));
    return n;
  }

 private:
  // The partitions of the matched writer `h`, looked up once per writer
  // (KeyMatchesPartition, partition.h); null if Cyclone no longer knows it.
  const std::vector<std::string>* PartitionsOf(dds_instance_handle_t h) const {
    auto it = partitions_.find(h);
    if (it != partitions_.end()) return &it->second;
    dds_builtintopic_endpoint_t* pub = dds_get_matched_publication_data(reader_, h);
    if (pub == nullptr) return nullptr;
    std::vector<std::string> names;
    uint32_t n = 0;
    char** ps = nullptr;
    if (pub->qos != nullptr && dds_qget_partition(pub->qos, &n, &ps)) {
      for (uint32_t i = 0; i < n; ++i) {
        names.emplace_back(ps[i]);
        dds_free(ps[i]);
      }
      dds_free(ps);
    }
    dds_builtintopic_free_endpoint(pub);
    // Cyclone reports "no partition" as the one default partition "".
    if (names.size() == 1 && names[0].empty()) names.clear();
    return &(partitions_[h] = std::move(names));
  }

  std::shared_ptr<Core> core_;
  ListenerState* state_;
  std::string where_;
  mutable std::map<dds_instance_handle_t, std::vector<std::string>> partitions_;  // guarded by mu_
  dds_entity_t reader_ = 0;
  dds_entity_t any_ = 0;  // read condition: any sample present
  mutable std::mutex mu_;  // guards the loan arrays and partitions_
  std::array<void*, 64> loans_{};
  std::array<dds_sample_info_t, 64> infos_{};
};

class CycloneBus final : public Bus {
 public:
  CycloneBus(int domain_id, const std::string& name)
      : Bus(proto::CYCLONEDDS, domain_id, name), core_(std::make_shared<Core>()) {
    core_->domain_id = domain_id;
    core_->domain_ref = AcquireDomain(domain_id);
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
  std::unique_ptr<Endpoint> NewWriter(const TopicSpec& spec, const std::string& partition) override {
    return VisitKind(spec.kind, [&]<class T>(Tag<T>) -> std::unique_ptr<Endpoint> {
      return std::make_unique<CycloneWriter<T>>(spec, notifier(), core_, partition);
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
