// Where an installed uavloc keeps its data (cmake/package.cmake): the package
// puts the binary in <prefix>/bin and the checkout's data folders, in the
// checkout's layout, under <prefix>/share/uavloc (deploy/configs,
// deploy/models, deploy/dds, world/suites). The lookups that first try the
// folder above the binary (a build tree inside a checkout) try this one next,
// so `/usr/bin/uavloc eval --maps test --policy best` needs no checkout.
// Header-only: the bus, the world and the front end each look up their own
// folder and link different libraries.
#pragma once

#include <filesystem>
#include <system_error>

namespace uavloc {

// <directory of the running binary>/../share/uavloc, or "" when the running
// binary cannot be named (/proc not mounted). Not checked for existence.
inline std::filesystem::path InstalledDataDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  return (exe.parent_path() / ".." / "share" / "uavloc").lexically_normal();
}

}  // namespace uavloc
