# uavloc — decentralized drone-swarm target localization with recurrent PPO over DDS.
cmake_minimum_required(VERSION 3.22)
# The version is the package's (deploy/package.sh) and `uavloc --version`'s.
project(uavloc VERSION 1.0.0 LANGUAGES CXX)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Portable by default (PERF_NOTES: a machine of the same kind may differ); opt in
# to the host's ISA (AVX2/FMA/AVX-512 on the EPYC here) for speed.
option(UAVLOC_NATIVE "Tune for the build machine (-march=native)" OFF)
option(UAVLOC_WITH_DDS "Build the Fast DDS and Cyclone DDS bus backends" ON)
# Developers working on one part can compile only some unit tests (regex on file name).
set(UAVLOC_TEST_FILTER ".*" CACHE STRING "Regex of tests/*_test.cc files to build")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
# Eigen parallelises its products only with OpenMP, which is never enabled here;
# say so explicitly: training threads are ours (common/thread_pool.h, learner.threads),
# and Eigen threads on top of them would fight them for the cores.
add_compile_definitions(EIGEN_DONT_PARALLELIZE)
# One Eigen ABI for every translation unit, whatever its instruction set: the NN
# kernels are built once per x86-64 level and must pass matrices to and from
# baseline code (cmake/nn_kernels.cmake explains why 64).
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=64 EIGEN_MAX_STATIC_ALIGN_BYTES=64)

# Warnings as errors for project code only (generated code is compiled without).
# -Wno-restrict: GCC 12 false positive on std::string concatenation at -O3 (GCC bug 105329).
set(UAVLOC_WARNINGS -Wall -Wextra -Werror -Wno-unused-parameter -Wno-restrict)
set(UAVLOC_OPT -O3)
if(UAVLOC_NATIVE)
  # GCC 12 warns inside its own AVX-512 intrinsics headers (Eigen's rsqrt path).
  list(APPEND UAVLOC_OPT -march=native -Wno-maybe-uninitialized -Wno-uninitialized)
endif()

function(uavloc_target_defaults t)
  target_compile_options(${t} PRIVATE ${UAVLOC_WARNINGS} ${UAVLOC_OPT})
  target_include_directories(${t} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
endfunction()

# --- protobuf messages (config, checkpoint, scenario suites) ---
file(GLOB UAVLOC_PROTOS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/common/proto/*.proto)
set(PROTO_OUT ${PROJECT_BINARY_DIR}/common/proto)
file(MAKE_DIRECTORY ${PROTO_OUT})
set(PROTO_SRCS)
foreach(p ${UAVLOC_PROTOS})
  get_filename_component(n ${p} NAME_WE)
  list(APPEND PROTO_SRCS ${PROTO_OUT}/${n}.pb.cc)
  add_custom_command(
    OUTPUT ${PROTO_OUT}/${n}.pb.cc ${PROTO_OUT}/${n}.pb.h
    COMMAND protobuf::protoc --proto_path=${PROJECT_SOURCE_DIR} --cpp_out=${PROJECT_BINARY_DIR} ${p}
    DEPENDS ${p} protobuf::protoc)
endforeach()
add_library(uavloc_proto STATIC ${PROTO_SRCS})
target_include_directories(uavloc_proto PUBLIC ${PROJECT_BINARY_DIR})
target_link_libraries(uavloc_proto PUBLIC protobuf::libprotobuf)
target_compile_options(uavloc_proto PRIVATE -O2)

# --- plain libraries: no DDS header in any of them ---
# Files are globbed so that adding a source needs no CMake edit; node files
# (*_node.cc, *_node_<part>.cc) wire a library to the bus and are built into the
# uavloc executable.
# Each library is one folder or a few (its rooms, e.g. agent/search agent/view).
macro(uavloc_library name)
  set(${name}_SRCS)
  foreach(dir ${ARGN})
    file(GLOB dir_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.cc)
    list(APPEND ${name}_SRCS ${dir_srcs})
  endforeach()
  list(FILTER ${name}_SRCS EXCLUDE REGEX ".*_node(_[a-z]+)?\\.cc$")
  if(NOT ${name}_SRCS)  # a library still being written
    file(WRITE ${PROJECT_BINARY_DIR}/${name}_empty.cc "")
    set(${name}_SRCS ${PROJECT_BINARY_DIR}/${name}_empty.cc)
  endif()
  add_library(${name} STATIC ${${name}_SRCS})
  uavloc_target_defaults(${name})
endmacro()

uavloc_library(uavloc_common common common/map common/sensing common/report)
target_link_libraries(uavloc_common PUBLIC uavloc_proto Eigen3::Eigen PNG::PNG Threads::Threads)

# Neural network and PPO maths (Eigen only): the kernels once per x86-64 level.
include(cmake/nn_kernels.cmake)

uavloc_library(uavloc_world world)
target_link_libraries(uavloc_world PUBLIC uavloc_common)
# world/suites.cc falls back to the source tree's world/suites (SuitesDir()).
target_compile_definitions(uavloc_world PRIVATE UAVLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

uavloc_library(uavloc_agent agent/search agent/view agent/mask agent/learned)
# agent/learned/swarm_collector runs a VecWorld in-process (agent/learned/README.md).
target_link_libraries(uavloc_agent PUBLIC uavloc_nn uavloc_world uavloc_common)

uavloc_library(uavloc_trainer trainer)
target_link_libraries(uavloc_trainer PUBLIC uavloc_agent uavloc_world uavloc_common)

# --- the bus: interface + in-process backend, vendor backends when enabled ---
add_subdirectory(common/bus)

# Plumbing the three runtime processes share (heartbeat, stop, logs): below
# the nodes, above the bus; nothing in it knows a vendor.
file(GLOB NODE_RUNTIME_SRCS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/common/node/*.cc)
add_library(uavloc_node_runtime STATIC ${NODE_RUNTIME_SRCS})
uavloc_target_defaults(uavloc_node_runtime)
target_link_libraries(uavloc_node_runtime PUBLIC uavloc_bus uavloc_proto)

# --- nodes and the one command-line front end ---
file(GLOB NODE_SRCS CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/world/*_node.cc ${PROJECT_SOURCE_DIR}/agent/node/*_node.cc
  ${PROJECT_SOURCE_DIR}/trainer/*_node.cc ${PROJECT_SOURCE_DIR}/world/*_node_*.cc
  ${PROJECT_SOURCE_DIR}/agent/node/*_node_*.cc ${PROJECT_SOURCE_DIR}/trainer/*_node_*.cc)
file(GLOB CLI_SRCS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/*.cc)
add_executable(uavloc ${NODE_SRCS} ${CLI_SRCS})
uavloc_target_defaults(uavloc)
target_link_libraries(uavloc PRIVATE uavloc_trainer uavloc_node_runtime uavloc_bus)
# uavloc serve: Debian's cpp-httplib is a compiled library whose header must see
# the same CPPHTTPLIB_* definitions it was built with (pkg-config gives them).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(uavloc PRIVATE PkgConfig::HTTPLIB)
# tools/model_shelf.cc falls back to the source tree for deploy/models/index.tsv (DataRoot()).
target_compile_definitions(uavloc PRIVATE UAVLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)

# --- uavloc serve's page (tools/web/index.html, docs/serve-api.md) ---
# Compiled into the binary: tools/web/embed.cmake turns the page into the raw
# string uavloc::cli::kWebPage in ${PROJECT_BINARY_DIR}/tools/web_page.h, again
# whenever the page changes; tools/web_server.cc includes "tools/web_page.h" (the
# binary dir is on uavloc's include path, uavloc_target_defaults).
set(UAVLOC_WEB_PAGE_H ${PROJECT_BINARY_DIR}/tools/web_page.h)
add_custom_command(OUTPUT ${UAVLOC_WEB_PAGE_H}
  COMMAND ${CMAKE_COMMAND} -DIN=${PROJECT_SOURCE_DIR}/tools/web/index.html -DOUT=${UAVLOC_WEB_PAGE_H}
          -P ${PROJECT_SOURCE_DIR}/tools/web/embed.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/tools/web/index.html ${PROJECT_SOURCE_DIR}/tools/web/embed.cmake
  COMMENT "Embedding tools/web/index.html (uavloc serve's page) into tools/web_page.h" VERBATIM)
target_sources(uavloc PRIVATE ${UAVLOC_WEB_PAGE_H})
# --- end of uavloc serve's page ---

# --- version, install rules and the Debian package (deploy/package.sh) ---
include(cmake/package.cmake)
