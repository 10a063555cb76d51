// TensorBoard event files (contract in tb_events.h).
#include "common/report/tb_events.h"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cstring>
#include <fstream>
#include <ctime>
#include <stdexcept>

namespace uavloc {

namespace {

// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), byte-wise table:
// a few hundred bytes per update, so speed does not matter.
const std::array<uint32_t, 256>& Table() {
  static const std::array<uint32_t, 256> t = [] {
    std::array<uint32_t, 256> r{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
      r[i] = c;
    }
    return r;
  }();
  return t;
}

void PutLe(std::string* out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out->push_back(char((v >> (8 * i)) & 0xff));
}

uint64_t GetLe(const char* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= uint64_t(uint8_t(p[i])) << (8 * i);
  return v;
}

double WallTime() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

uint32_t Crc32c(const void* data, size_t n) {
  const auto& t = Table();
  const auto* p = static_cast<const uint8_t*>(data);
  uint32_t c = 0xffffffffu;
  for (size_t i = 0; i < n; ++i) c = t[(c ^ p[i]) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

EventFileWriter::EventFileWriter(const std::string& dir) {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "localhost");
  path_ = dir + "/events.out.tfevents." + std::to_string(std::time(nullptr)) + "." + host + "." +
          std::to_string(getpid());
  out_ = std::make_unique<AppendFile>(path_, /*truncate=*/true);
  tensorboard::Event version;
  version.set_wall_time(WallTime());
  version.set_file_version("brain.Event:2");
  Write(version);
}

void EventFileWriter::Scalars(int64_t step,
                              const std::vector<std::pair<std::string, double>>& values) {
  tensorboard::Event e;
  e.set_wall_time(WallTime());
  e.set_step(step);
  for (const auto& [tag, v] : values) {
    tensorboard::SummaryValue* s = e.mutable_summary()->add_value();
    s->set_tag(tag);
    s->set_simple_value(float(v));
  }
  Write(e);
}

void EventFileWriter::Write(const tensorboard::Event& e) {
  const std::string data = e.SerializeAsString();
  std::string header;
  PutLe(&header, data.size(), 8);
  std::string record = header;
  PutLe(&record, MaskedCrc32c(header.data(), header.size()), 4);
  record += data;
  PutLe(&record, MaskedCrc32c(data.data(), data.size()), 4);
  out_->Append(record);
}

std::vector<tensorboard::Event> ReadEventFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<tensorboard::Event> events;
  size_t pos = 0;
  while (pos < bytes.size()) {
    const std::string where = path + ": record " + std::to_string(events.size());
    if (bytes.size() - pos < 12) throw std::runtime_error(where + ": truncated header");
    const char* p = bytes.data() + pos;
    const uint64_t n = GetLe(p, 8);
    if (uint32_t(GetLe(p + 8, 4)) != MaskedCrc32c(p, 8))
      throw std::runtime_error(where + ": length CRC mismatch");
    if (bytes.size() - pos - 12 < n + 4) throw std::runtime_error(where + ": truncated data");
    if (uint32_t(GetLe(p + 12 + n, 4)) != MaskedCrc32c(p + 12, n))
      throw std::runtime_error(where + ": data CRC mismatch");
    tensorboard::Event e;
    if (!e.ParseFromArray(p + 12, int(n))) throw std::runtime_error(where + ": not an Event");
    events.push_back(std::move(e));
    pos += 12 + n + 4;
  }
  return events;
}

}  // namespace uavloc
