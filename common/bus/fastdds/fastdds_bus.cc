// Fast DDS 2.9 backend of the bus (bus.h). One DomainParticipant per Bus with
// a default Publisher and Subscriber (more for partitions, partition.h); one
// Topic per topics.h entry, created on
// first use. QoS comes from topics.h on top of the XML defaults
// (deploy/dds/fastdds_profile.xml, loaded before any default QoS is read).
// Listeners only bump the bus Notifier; all reads happen in the caller's thread.
// Vendor return codes become BusError in FromVendor() only (fastdds_setup.cc);
// writer partitions come from discovery (fastdds_discovery.h); conversions live in
// fastdds_convert.h only.
#include <algorithm>
#include <array>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <mutex>
#include <stdexcept>

#include "common/bus/backends.h"
#include "common/bus/dds_config.h"
#include "common/bus/fastdds/fastdds_common.h"
#include "common/bus/fastdds/fastdds_convert.h"
#include "common/bus/fastdds/fastdds_discovery.h"
#include "common/bus/notifier.h"
#include "common/bus/security.h"

namespace uavloc::bus {
namespace fastdds_backend {

namespace {

[[noreturn]] void Fail(const std::string& what) { throw std::runtime_error("Fast DDS: " + what); }

// With DDS Security on, the likely reason an endpoint cannot be created.
std::string Denied() {
  const auto& sec = ProcessSecurity();
  return sec ? " (not granted by " + sec->permissions + "?)" : "";
}

// Hostile bytes must not escape as exceptions from deserialisation (fastcdr
// throws BadParamException for e.g. a boolean byte of 7, which the generated
// code does not catch): such a sample is dropped by Fast DDS instead.
template <class Base>
class SafeType final : public Base {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return Base::deserialize(payload, data);
    } catch (...) {
      return false;
    }
  }
};

class WriterListener final : public dds::DataWriterListener {
 public:
  explicit WriterListener(std::shared_ptr<Notifier> n) : notifier_(std::move(n)) {}
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    matched.store(s.current_count);
    notifier_->Notify();
  }
  std::atomic<int> matched{0};

 private:
  std::shared_ptr<Notifier> notifier_;
};

class ReaderListener final : public dds::DataReaderListener {
 public:
  explicit ReaderListener(std::shared_ptr<Notifier> n) : notifier_(std::move(n)) {}
  void on_data_available(dds::DataReader*) override { notifier_->Notify(); }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (s.current_count_change > 0) writers_.push_back(s.last_publication_handle);
      if (s.current_count_change < 0)
        writers_.erase(std::remove(writers_.begin(), writers_.end(), s.last_publication_handle),
                       writers_.end());
    }
    matched.store(s.current_count);
    notifier_->Notify();
  }
  std::vector<eprosima::fastrtps::rtps::InstanceHandle_t> MatchedWriters() const {
    std::lock_guard<std::mutex> lock(mu_);
    return writers_;
  }
  std::atomic<int> matched{0};

 private:
  mutable std::mutex mu_;
  std::vector<eprosima::fastrtps::rtps::InstanceHandle_t> writers_;  // matched now
  std::shared_ptr<Notifier> notifier_;
};

// The participant and what hangs off it; shared by the Bus and its endpoints,
// so it dies (and joins Fast DDS's participant threads) with the last of them.
// Listeners live here too: a callback still running while an endpoint is
// deleted must not touch a freed listener.
struct Core {
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  DiscoveryListener discovery;  // outlives the participant (deleted in ~Core's body)
  std::mutex mu;  // guards everything below and entity creation / deletion
  std::array<dds::Topic*, kNumTopics> topics{};
  // Partitions are a Publisher / Subscriber QoS in Fast DDS: one publisher per
  // partition a writer asked for, one subscriber for the per-drone readers.
  std::map<std::string, dds::Publisher*> partition_publishers;
  dds::Subscriber* per_drone_subscriber = nullptr;
  std::vector<std::unique_ptr<WriterListener>> writer_listeners;
  std::vector<std::unique_ptr<ReaderListener>> reader_listeners;

  ~Core() {
    if (participant == nullptr) return;
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }

  // Called with mu held.
  dds::Publisher* PublisherFor(const std::string& partition) {
    if (partition.empty()) return publisher;
    dds::Publisher*& p = partition_publishers[partition];
    if (p != nullptr) return p;
    dds::PublisherQos qos = participant->get_default_publisher_qos();
    qos.partition().push_back(partition.c_str());
    p = participant->create_publisher(qos);
    if (p == nullptr) Fail("create_publisher(partition '" + partition + "') failed" + Denied());
    return p;
  }
  dds::Subscriber* SubscriberFor(const TopicSpec& spec) {
    if (!PerDrone(spec.topic)) return subscriber;
    if (per_drone_subscriber != nullptr) return per_drone_subscriber;
    dds::SubscriberQos qos = participant->get_default_subscriber_qos();
    for (const std::string& name : PerDroneReaderPartitions()) qos.partition().push_back(name.c_str());
    per_drone_subscriber = participant->create_subscriber(qos);
    if (per_drone_subscriber == nullptr) Fail("create_subscriber(every partition) failed" + Denied());
    return per_drone_subscriber;
  }
  template <class T>
  dds::Topic* TopicFor(const TopicSpec& spec) {
    dds::Topic*& topic = topics[static_cast<int>(spec.topic)];
    if (topic != nullptr) return topic;
    dds::TypeSupport type(new SafeType<typename Traits<T>::PubSub>());
    if (FromVendor(type.register_type(participant)) != BusError::kOk)
      Fail(std::string("register_type ") + spec.type_name + " failed");
    topic = participant->create_topic(spec.name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) Fail(std::string("create_topic ") + spec.name + " failed");
    return topic;
  }
};

template <class T>
class FastWriter final : public TopicWriter<T> {
 public:
  FastWriter(const TopicSpec& spec, std::shared_ptr<Notifier> notifier, std::shared_ptr<Core> core,
             const std::string& partition)
      : TopicWriter<T>(spec, notifier), core_(std::move(core)) {
    std::lock_guard<std::mutex> lock(core_->mu);
    dds::Topic* topic = core_->TopicFor<T>(spec);
    publisher_ = core_->PublisherFor(partition);
    dds::DataWriterQos qos = publisher_->get_default_datawriter_qos();
    ApplyQos(spec, &qos);
    qos.reliability().max_blocking_time = {1, 0};  // a stuck reliable write fails after 1 s
    core_->writer_listeners.push_back(std::make_unique<WriterListener>(notifier));
    listener_ = core_->writer_listeners.back().get();
    writer_ = publisher_->create_datawriter(topic, qos, listener_,
                                            dds::StatusMask::publication_matched());
    if (writer_ == nullptr)
      Fail(std::string("create_datawriter on ") + spec.name +
           (partition.empty() ? "" : " in partition '" + partition + "'") + " failed" + Denied());
  }
  ~FastWriter() override {
    std::lock_guard<std::mutex> lock(core_->mu);
    publisher_->delete_datawriter(writer_);
  }

  bool WriteUnchecked(const T& msg) override {
    std::lock_guard<std::mutex> lock(mu_);
    Traits<T>::ToWire(msg, &wire_);
    const BusError e = FromVendor(writer_->write(&wire_, dds::HANDLE_NIL));
    if (e == BusError::kOk) return true;
    if (this->failed_.fetch_add(1) == 0)
      std::fprintf(stderr,
                   "uavloc bus: Fast DDS write on %s failed: %s (further failures counted)\n",
                   this->spec_.name, BusErrorName(e));
    return false;
  }
  int Matched() const override { return listener_->matched.load(); }

 private:
  std::shared_ptr<Core> core_;
  dds::Publisher* publisher_ = nullptr;  // owned by the participant
  WriterListener* listener_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
  std::mutex mu_;                  // guards wire_
  typename Traits<T>::Wire wire_;  // reused: no allocation once warmed up
};

template <class T>
class FastReader final : public TopicReader<T> {
 public:
  FastReader(const TopicSpec& spec, std::shared_ptr<Notifier> notifier, std::shared_ptr<Core> core)
      : TopicReader<T>(spec, notifier),
        core_(std::move(core)),
        where_(std::string("fastdds reader ") + spec.name) {
    std::lock_guard<std::mutex> lock(core_->mu);
    dds::Topic* topic = core_->TopicFor<T>(spec);
    subscriber_ = core_->SubscriberFor(spec);
    dds::DataReaderQos qos = subscriber_->get_default_datareader_qos();
    ApplyQos(spec, &qos);
    core_->reader_listeners.push_back(std::make_unique<ReaderListener>(notifier));
    listener_ = core_->reader_listeners.back().get();
    reader_ = subscriber_->create_datareader(topic, qos, listener_,
                                                   dds::StatusMask::data_available()
                                                       << dds::StatusMask::subscription_matched());
    if (reader_ == nullptr) Fail(std::string("create_datareader on ") + spec.name + " failed" + Denied());
  }
  ~FastReader() override {
    std::lock_guard<std::mutex> lock(core_->mu);
    subscriber_->delete_datareader(reader_);
  }

  // Not get_unread_count(): Fast DDS 2.9.1 asserts inside it (DataReaderHistory.cpp:566,
  // "ret_val == counters_.samples_unread") once a KEEP_LAST instance has replaced
  // an unread sample — seen in the trainer under load. We only ever take, so
  // "an untaken sample" is the same question.
  bool HasData() const override {
    dds::SampleInfo info;
    return reader_->get_first_untaken_info(&info) == ReturnCode_t::RETCODE_OK;
  }
  int Matched() const override { return listener_->matched.load(); }
  int MatchedIn(const std::string& partition) const override {
    int n = 0;
    std::vector<std::string> names;
    for (const auto& h : listener_->MatchedWriters())
      if (core_->discovery.PartitionsOf(h, &names) &&
          std::find(names.begin(), names.end(), partition) != names.end())
        ++n;
    return n;
  }

  int Take(std::vector<T>* out, int max) override {
    std::lock_guard<std::mutex> lock(mu_);
    int n = 0;
    dds::SampleInfo info;
    while (n < max) {
      if (FromVendor(reader_->take_next_sample(&wire_, &info)) != BusError::kOk) break;
      if (!info.valid_data) continue;  // dispose / unregister notices carry no sample
      if (int(out->size()) <= n) out->resize(size_t(n) + 1);
      Traits<T>::FromWire(wire_, &(*out)[size_t(n)]);
      // Looked up once per run of samples from one writer (a writer's GUID,
      // hence its partitions, never changes): no copy per sample.
      if (PerDrone(this->spec_.topic) && !(known_ && info.publication_handle == last_writer_)) {
        known_ = core_->discovery.PartitionsOf(info.publication_handle, &partitions_);
        last_writer_ = info.publication_handle;
      }
      const bool checked = PerDrone(this->spec_.topic) && known_;
      if (this->AcceptFrom((*out)[size_t(n)], where_.c_str(), checked ? &partitions_ : nullptr)) ++n;
    }
    out->resize(size_t(n));
    return n;
  }

 private:
  std::shared_ptr<Core> core_;
  std::string where_;
  dds::Subscriber* subscriber_ = nullptr;  // owned by the participant
  ReaderListener* listener_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  std::mutex mu_;                  // guards wire_ and partitions_
  std::vector<std::string> partitions_;  // of last_writer_, if known_
  eprosima::fastrtps::rtps::InstanceHandle_t last_writer_;
  bool known_ = false;
  typename Traits<T>::Wire wire_;  // reused: no allocation once warmed up
};

class FastBus final : public Bus {
 public:
  FastBus(int domain_id, const std::string& name)
      : Bus(proto::FASTDDS, domain_id, name), core_(std::make_shared<Core>()) {
    LoadProfilesOnce();
    dds::DomainParticipantFactory* f = dds::DomainParticipantFactory::get_instance();
    dds::DomainParticipantQos qos = f->get_default_participant_qos();
    qos.name(name);
    const std::optional<SecurityFiles>& sec = ProcessSecurity();
    if (sec) AddSecurityProperties(*sec, &qos);
    core_->participant =
        f->create_participant(domain_id, qos, &core_->discovery, dds::StatusMask::none());
    if (core_->participant == nullptr && sec)  // never an insecure participant instead
      Fail("create_participant(domain " + std::to_string(domain_id) + ", '" + name +
           "') refused the security files of '" + sec->identity + "' in " + sec->dir +
           " (the plugin's reason is logged above)");
    if (core_->participant == nullptr)
      Fail("create_participant(domain " + std::to_string(domain_id) + ", '" + name + "') failed");
    core_->publisher = core_->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    core_->subscriber = core_->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (core_->publisher == nullptr || core_->subscriber == nullptr)
      Fail("create_publisher/subscriber failed");
  }

 protected:
  std::unique_ptr<Endpoint> NewWriter(const TopicSpec& spec, const std::string& partition) override {
    return VisitKind(spec.kind, [&]<class T>(Tag<T>) -> std::unique_ptr<Endpoint> {
      return std::make_unique<FastWriter<T>>(spec, notifier(), core_, partition);
    });
  }
  std::unique_ptr<Endpoint> NewReader(const TopicSpec& spec) override {
    return VisitKind(spec.kind, [&]<class T>(Tag<T>) -> std::unique_ptr<Endpoint> {
      return std::make_unique<FastReader<T>>(spec, notifier(), core_);
    });
  }

 private:
  std::shared_ptr<Core> core_;
};

}  // namespace
}  // namespace fastdds_backend

std::unique_ptr<Bus> MakeFastDdsBus(int domain_id, const std::string& name) {
  return std::make_unique<fastdds_backend::FastBus>(domain_id, name);
}

}  // namespace uavloc::bus
