// Which build of the NN kernels this process runs (cmake/nn_kernels.cmake):
// libuavloc_nn_kernels.so exists once per instruction-set level, and glibc's
// loader picks the best one the CPU supports at start. `uavloc --version`
// prints these, so a slow or differing run can be traced to its level.
#pragma once

#include <string>

namespace uavloc::nn {

// The level the loaded kernels were compiled for: "x86-64" (baseline SSE2),
// "x86-64-v3" (AVX2 + FMA), "x86-64-v4" (AVX-512), "native" (-march=native
// build), or the architecture name elsewhere (e.g. "aarch64": NEON).
const char* KernelLevel();

// The vector instructions the kernels were compiled with, widest first and
// space-separated: e.g. "AVX2 FMA " (x86-64-v3), "SSE2 " (baseline), "NEON ".
const char* KernelSimd();

// The file the kernels were loaded from (dladdr); "" if unknown.
std::string KernelLibraryPath();

}  // namespace uavloc::nn
