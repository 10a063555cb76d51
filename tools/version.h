// `uavloc --version` (tools/version.cc).
#pragma once

namespace uavloc::cli {

// Prints version, commit and the NN kernel level in use to stdout; returns 0.
int PrintVersion();

}  // namespace uavloc::cli
