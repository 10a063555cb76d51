// Writer partitions as Fast DDS discovery reports them (fastdds_bus.cc):
// vendor headers, include only from common/bus/fastdds/.
#pragma once

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace uavloc::bus::fastdds_backend {

namespace dds = eprosima::fastdds::dds;

// The partitions of every writer this participant discovered, by the handle
// a sample's SampleInfo::publication_handle names (Fast DDS 2.9's
// DataReader::get_matched_publication_data is unsupported): what the readers'
// KeyMatchesPartition checks (partition.h).
class DiscoveryListener final : public dds::DomainParticipantListener {
 public:
  void on_publisher_discovery(dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    const std::string key = Key(eprosima::fastrtps::rtps::InstanceHandle_t(info.info.guid()));
    std::lock_guard<std::mutex> lock(mu_);
    if (info.status == eprosima::fastrtps::rtps::WriterDiscoveryInfo::REMOVED_WRITER)
      partitions_.erase(key);
    else
      partitions_[key] = info.info.m_qos.m_partition.names();
  }
  // Copies the partitions of the writer `h` into *out; false if not (yet) discovered.
  bool PartitionsOf(const eprosima::fastrtps::rtps::InstanceHandle_t& h,
                    std::vector<std::string>* out) const {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = partitions_.find(Key(h));
    if (it == partitions_.end()) return false;
    *out = it->second;
    return true;
  }

 private:
  static std::string Key(const eprosima::fastrtps::rtps::InstanceHandle_t& h) {
    const eprosima::fastrtps::rtps::octet* v = h.value;
    return std::string(reinterpret_cast<const char*>(v), 16);
  }
  mutable std::mutex mu_;
  std::map<std::string, std::vector<std::string>> partitions_;
};

}  // namespace uavloc::bus::fastdds_backend
