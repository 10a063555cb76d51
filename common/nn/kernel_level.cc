#include "common/nn/kernel_level.h"

#include <dlfcn.h>

#ifndef UAVLOC_KERNEL_LEVEL
#define UAVLOC_KERNEL_LEVEL "unknown"
#endif

namespace uavloc::nn {

const char* KernelLevel() { return UAVLOC_KERNEL_LEVEL; }

const char* KernelSimd() {
  // The compiler's flags for this library, so it names the copy loaded, not
  // the (baseline) executable asking. Eigen's own SimdInstructionSetsInUse()
  // does not tell AVX from AVX2 + FMA.
  return ""
#if defined(__AVX512F__)
         "AVX-512 "
#endif
#if defined(__AVX2__)
         "AVX2 "
#endif
#if defined(__FMA__)
         "FMA "
#endif
#if defined(__AVX__) && !defined(__AVX2__)
         "AVX "
#endif
#if defined(__SSE4_2__) && !defined(__AVX__)
         "SSE4.2 "
#endif
#if defined(__SSE2__) && !defined(__SSE4_2__)
         "SSE2 "
#endif
#if defined(__ARM_NEON)
         "NEON "
#endif
#if defined(EIGEN_DONT_VECTORIZE)
         "(Eigen not vectorized) "
#endif
      ;
}

std::string KernelLibraryPath() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&KernelLevel), &info) == 0 || info.dli_fname == nullptr)
    return "";
  return info.dli_fname;
}

}  // namespace uavloc::nn
