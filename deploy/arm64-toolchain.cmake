# Cross-compiling uavloc for arm64 on an amd64 Debian 12 host (deploy/package.sh
# --arch arm64; deploy/setup_arm64.sh installs what it needs): Debian's cross
# compilers (crossbuild-essential-arm64) and the :arm64 multi-arch libraries in
# /usr/lib/aarch64-linux-gnu. Code generators run on the host: protoc,
# fastddsgen and Cyclone DDS' idlc are the amd64 ones (same versions).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
# Libraries and headers from the target's multi-arch paths; programs from the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
# Unit tests run under qemu-user (tests/arm64/run_arm64.sh): ctest and
# gtest_discover_tests prefix the binary with this.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/aarch64-linux-gnu)
