// RawWriterForTest (raw_writer.h) on Fast DDS: a TopicDataType whose "sample"
// is a byte vector copied verbatim into the payload, registered under the real
// wire type name so that readers of both vendors match it.
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <stdexcept>

#include "common/bus/fastdds/fastdds_common.h"
#include "common/bus/notifier.h"
#include "common/bus/raw_writer.h"

namespace uavloc::bus {
namespace fastdds_backend {
namespace {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

class RawType final : public dds::TopicDataType {
 public:
  explicit RawType(const char* name) {
    setName(name);
    m_typeSize = 64 * 1024;  // initial payload size; larger samples reallocate
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const auto* bytes = static_cast<const std::vector<uint8_t>*>(data);
    if (payload->max_size < bytes->size()) return false;
    std::memcpy(payload->data, bytes->data(), bytes->size());
    payload->length = uint32_t(bytes->size());
    payload->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(SerializedPayload_t*, void*) override { return false; }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return uint32_t(static_cast<const std::vector<uint8_t>*>(data)->size()); };
  }
  void* createData() override { return new std::vector<uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<uint8_t>*>(data); }
  bool getKey(void*, InstanceHandle_t*, bool) override { return false; }
};

class MatchListener final : public dds::DataWriterListener {
 public:
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    matched.store(s.current_count);
    notifier.Notify();
  }
  std::atomic<int> matched{0};
  Notifier notifier;
};

class FastRawWriter final : public RawWriterForTest {
 public:
  FastRawWriter(int domain_id, const TopicSpec& spec) {
    LoadProfilesOnce();
    auto* f = dds::DomainParticipantFactory::get_instance();
    participant_ = f->create_participant(domain_id, f->get_default_participant_qos());
    if (participant_ == nullptr) throw std::runtime_error("Fast DDS: raw test participant failed");
    dds::TypeSupport type(new RawType(spec.type_name));
    type.register_type(participant_);
    dds::Topic* topic =
        participant_->create_topic(spec.name, spec.type_name, dds::TOPIC_QOS_DEFAULT);
    dds::Publisher* pub = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    dds::DataWriterQos qos = pub->get_default_datawriter_qos();
    ApplyQos(spec, &qos);
    writer_ =
        pub->create_datawriter(topic, qos, &listener_, dds::StatusMask::publication_matched());
    if (writer_ == nullptr) throw std::runtime_error("Fast DDS: raw test writer failed");
  }
  ~FastRawWriter() override {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  bool Write(const std::vector<uint8_t>& body) override {
    std::vector<uint8_t> payload(4 + body.size(), 0);
    payload[1] = 0x01;  // encapsulation CDR_LE, options 0
    if (!body.empty()) std::memcpy(payload.data() + 4, body.data(), body.size());
    return FromVendor(writer_->write(&payload, dds::HANDLE_NIL)) == BusError::kOk;
  }
  bool WaitForMatched(int n, Millis timeout) override {
    return listener_.notifier.Wait([&] { return listener_.matched.load() >= n; }, timeout);
  }

 private:
  MatchListener listener_;
  dds::DomainParticipant* participant_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
};

}  // namespace
}  // namespace fastdds_backend

std::unique_ptr<RawWriterForTest> MakeRawWriterForTest(int domain_id, Topic topic) {
  const TopicSpec& spec = Spec(topic);
  if (IsKeyed(spec.kind))
    throw std::invalid_argument(std::string("raw test writer: ") + spec.name + " is keyed");
  return std::make_unique<fastdds_backend::FastRawWriter>(domain_id, spec);
}

}  // namespace uavloc::bus
