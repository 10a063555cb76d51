#include "common/proto_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace uavloc {
namespace {

[[noreturn]] void Fail(const std::string& path, const char* call) {
  throw std::runtime_error(path + ": " + call + " failed: " + std::strerror(errno));
}

// Writes all of `bytes`; false with errno set on a failure (ENOSPC, EIO...).
// A short write (the disk filled up in the middle) is retried, and the retry
// reports the reason.
bool WriteAll(int fd, const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    if (n == 0) {
      errno = ENOSPC;
      return false;
    }
    done += size_t(n);
  }
  return true;
}

}  // namespace

void WriteFileAtomic(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) Fail(tmp, "open");
  // Whatever fails, the half-written temp file goes: it would hold the space
  // a full disk needs, and it is never mistaken for the real file.
  auto give_up = [&](const char* call) {
    const int saved = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    errno = saved;
    Fail(tmp, call);
  };
  if (!WriteAll(fd, bytes)) give_up("write");
  if (::fsync(fd) != 0) give_up("fsync");
  if (::close(fd) != 0) {
    const int saved = errno;
    ::unlink(tmp.c_str());
    errno = saved;
    Fail(tmp, "close");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    ::unlink(tmp.c_str());
    errno = saved;
    Fail(path, "rename");
  }
  // Persist the rename itself.
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void WriteProtoAtomic(const std::string& path, const google::protobuf::Message& message) {
  std::string bytes;
  if (!message.SerializeToString(&bytes)) throw std::runtime_error(path + ": cannot serialise");
  WriteFileAtomic(path, bytes);
}

void ReadProto(const std::string& path, google::protobuf::Message* message) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  if (!message->ParseFromString(ss.str()))
    throw std::invalid_argument(path + ": not a valid " + message->GetTypeName() +
                                " (truncated or wrong file?)");
}

AppendFile::AppendFile(const std::string& path, bool truncate) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | (truncate ? O_TRUNC : 0), 0644);
  if (fd_ < 0) Fail(path, "open");
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int saved = errno;
    ::close(fd_);
    errno = saved;
    Fail(path, "fstat");
  }
  size_ = st.st_size;
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::Append(const std::string& record) {
  if (WriteAll(fd_, record)) {
    size_ += int64_t(record.size());
    return;
  }
  const int saved = errno;
  // Cut a partial record back off (shrinking a file needs no free space).
  [[maybe_unused]] const int cut = ::ftruncate(fd_, size_);
  errno = saved;
  Fail(path_, "write");
}

}  // namespace uavloc
