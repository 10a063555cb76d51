// `uavloc --version`: what is running, for a bug report or a fleet check —
// the project version, the commit it was built from, and which build of the
// NN kernels the loader chose for this CPU (common/nn/kernel_level.h).
#include "tools/version.h"

#include <iostream>
#include <string>

#include "common/nn/kernel_level.h"
#include "tools/version_info.h"

namespace uavloc::cli {

int PrintVersion() {
  std::string simd = nn::KernelSimd();
  if (!simd.empty() && simd.back() == ' ') simd.pop_back();
  std::cout << "uavloc " << UAVLOC_VERSION << "\n"
            << "commit " << UAVLOC_COMMIT << "\n"
            << "nn kernels " << nn::KernelLevel() << " (" << simd << ")\n";
  const std::string lib = nn::KernelLibraryPath();
  if (!lib.empty()) std::cout << "nn library " << lib << "\n";
  return 0;
}

}  // namespace uavloc::cli
