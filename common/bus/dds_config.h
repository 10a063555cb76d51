// Where the DDS XML profiles live (deploy/dds/). The vendor backends load
// fastdds_profile.xml / cyclonedds.xml from here unless the user points the
// vendor at their own file (FASTRTPS_DEFAULT_PROFILES_FILE, CYCLONEDDS_URI).
// No vendor header here.
#pragma once

#include <string>

namespace uavloc::bus {

// Absolute path of deploy/dds/<file>, searched (1) relative to the running
// executable (<exe dir>/../deploy/dds, <exe dir>/../../deploy/dds: an installed
// tree or a build directory inside the source tree) and (2) in the source tree
// this library was compiled from (UAVLOC_SOURCE_DIR). "" if none exists.
std::string FindDdsConfigFile(const std::string& file);

// True if the environment variable `name` is set and not empty.
bool EnvSet(const char* name);

}  // namespace uavloc::bus
