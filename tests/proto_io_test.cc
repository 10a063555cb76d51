// Durable files (common/proto_io.h): what a full disk leaves behind. /dev/full
// answers every write with ENOSPC, like a filled disk.
#include "common/proto_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace uavloc {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(DurableFiles, AppendOnAFullDiskThrowsNamingTheFile) {
  // GIVEN an append-only file on a device that is always full
  AppendFile f("/dev/full", /*truncate=*/false);
  // WHEN a record is appended THEN the error names the file and the reason
  try {
    f.Append("env_steps,loss\n");
    FAIL() << "no error on /dev/full";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "/dev/full: write failed: No space left on device");
  }
}

TEST(DurableFiles, AtomicWriteReplacesWholeOrNotAtAll) {
  const fs::path dir = fs::temp_directory_path() / ("uavloc_proto_io_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "report.json").string();
  // GIVEN a good file
  WriteFileAtomic(path, "{\"good\":1}\n");
  EXPECT_EQ(Slurp(path), "{\"good\":1}\n");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  // WHEN a rewrite cannot even create its temp file (a directory is in the way)
  fs::create_directories(path + ".tmp");
  EXPECT_THROW(WriteFileAtomic(path, "{\"bad\":1}\n"), std::runtime_error);
  // THEN the good file is untouched
  EXPECT_EQ(Slurp(path), "{\"good\":1}\n");
  // AND appends grow by whole records
  fs::remove(path + ".tmp");
  {
    AppendFile a((dir / "metrics.csv").string(), /*truncate=*/true);
    a.Append("a,b\n");
    a.Append("1,2\n");
    EXPECT_EQ(a.size(), 8);
  }
  AppendFile again((dir / "metrics.csv").string(), /*truncate=*/false);
  EXPECT_EQ(again.size(), 8);  // reopened for append: the size it had
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uavloc
