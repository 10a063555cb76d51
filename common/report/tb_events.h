// TensorBoard event files with protobuf alone (no TensorFlow): scalar
// summaries as TensorFlow `Event` messages (common/proto/tensorboard.proto,
// TensorFlow's field numbers) framed as TFRecords:
//   uint64 length | uint32 masked CRC-32C(length) | data | uint32 masked CRC-32C(data)
// little-endian, mask(c) = ((c >> 15) | (c << 17)) + 0xa282ead8 (TensorFlow's
// tensorflow/core/lib/hash/crc32c.h). The file is
// <dir>/events.out.tfevents.<unix seconds>.<host>.<pid>, its first event the
// version "brain.Event:2"; TensorBoard (`tensorboard --logdir runs`) reads
// every such file in a run directory, so a resumed trainer simply starts a new one.
// Not thread-safe. Errors (unwritable file, full disk) throw std::runtime_error
// naming it; the file then still ends at a whole record (AppendFile).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/proto/tensorboard.pb.h"
#include "common/proto_io.h"

namespace uavloc {

uint32_t Crc32c(const void* data, size_t n);
inline uint32_t MaskedCrc32c(const void* data, size_t n) {
  const uint32_t c = Crc32c(data, n);
  return ((c >> 15) | (c << 17)) + 0xa282ead8u;
}

class EventFileWriter {
 public:
  explicit EventFileWriter(const std::string& dir);
  EventFileWriter(const EventFileWriter&) = delete;
  EventFileWriter& operator=(const EventFileWriter&) = delete;
  const std::string& path() const { return path_; }
  // One event with a scalar per (tag, value) at x = step; flushed at once,
  // so TensorBoard shows it while the run goes on.
  void Scalars(int64_t step, const std::vector<std::pair<std::string, double>>& values);

 private:
  void Write(const tensorboard::Event& e);
  std::string path_;
  std::unique_ptr<AppendFile> out_;
};

// Reads an event file back, checking both CRCs of every record. Throws
// std::runtime_error naming the file and record on a short or corrupt record.
std::vector<tensorboard::Event> ReadEventFile(const std::string& path);

}  // namespace uavloc
