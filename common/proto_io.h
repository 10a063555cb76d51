// Durable files: checkpoints, policies and reports are written atomically
// (temp file in the same directory, fsync, rename, fsync of the directory) so
// a crash or a full disk mid-write never leaves a truncated file where a good
// one was; the run's CSV and event files grow by whole records only.
#pragma once

#include <google/protobuf/message.h>

#include <cstdint>
#include <string>

namespace uavloc {

// Replaces `path` with `bytes` atomically via `path`.tmp. On failure the
// temp file is removed (a full disk gets its space back), `path` is left as it
// was, and std::runtime_error names the file and the failing call, e.g.
// "run/checkpoint.pb.tmp: write failed: No space left on device".
void WriteFileAtomic(const std::string& path, const std::string& bytes);
// WriteFileAtomic of the serialised message.
void WriteProtoAtomic(const std::string& path, const google::protobuf::Message& message);
// Throws std::invalid_argument naming the path if missing or not a valid message.
void ReadProto(const std::string& path, google::protobuf::Message* message);

// A file that grows by whole records (a CSV row, a TFRecord): each Append is
// one write(); a short or failed one is cut back off, so the file never ends
// in half a record, and throws std::runtime_error naming the file and errno
// ("run/metrics.csv: write failed: No space left on device"). Not thread-safe.
class AppendFile {
 public:
  // Opens (creating) `path`; `truncate` empties it first. Throws naming it.
  AppendFile(const std::string& path, bool truncate);
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  void Append(const std::string& record);
  int64_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  int64_t size_ = 0;
};

}  // namespace uavloc
