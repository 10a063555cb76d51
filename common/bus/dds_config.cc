#include "common/bus/dds_config.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <vector>

#include "common/install_dir.h"

namespace uavloc::bus {

std::string FindDdsConfigFile(const std::string& file) {
  namespace fs = std::filesystem;
  std::vector<fs::path> dirs;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path() / ".." / "deploy" / "dds");
    dirs.push_back(exe.parent_path() / ".." / ".." / "deploy" / "dds");
  }
  // An installed package (common/install_dir.h).
  if (const fs::path share = InstalledDataDir(); !share.empty()) dirs.push_back(share / "deploy" / "dds");
#ifdef UAVLOC_SOURCE_DIR
  dirs.push_back(fs::path(UAVLOC_SOURCE_DIR) / "deploy" / "dds");
#endif
  for (const fs::path& d : dirs) {
    const fs::path p = d / file;
    if (fs::is_regular_file(p, ec)) return fs::weakly_canonical(p, ec).string();
  }
  return "";
}

bool EnvSet(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0';
}

}  // namespace uavloc::bus
