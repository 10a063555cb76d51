# The typed bus: interface + validation + in-process backend (always), and the
# Fast DDS and Cyclone DDS backends (UAVLOC_WITH_DDS). Only the sources under
# fastdds/ and cyclonedds/ include vendor headers; each is compiled into an
# object library of its own (own include path: both generators write uavloc.h)
# and folded into the one static library uavloc_bus, which links the vendor
# libraries PRIVATE. Generated code is compiled without -Werror.
file(GLOB BUS_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(uavloc_bus STATIC ${BUS_SRCS})
uavloc_target_defaults(uavloc_bus)
target_link_libraries(uavloc_bus PUBLIC uavloc_proto Threads::Threads)
# security.cc checks the DDS Security files with OpenSSL (what both vendors' plugins use).
find_package(OpenSSL REQUIRED)
target_link_libraries(uavloc_bus PRIVATE OpenSSL::Crypto)
# dds_config.cc finds deploy/dds/ in the source tree as a fallback.
target_compile_definitions(uavloc_bus PRIVATE UAVLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

set(UAVLOC_IDL ${PROJECT_SOURCE_DIR}/idl/uavloc.idl)

if(UAVLOC_WITH_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
  find_package(CycloneDDS REQUIRED)
  # idlc emits C; the vendor objects end up in a C++ link, so no C runtime is added.
  enable_language(C)
  add_subdirectory(fastdds)
  add_subdirectory(cyclonedds)
  target_sources(uavloc_bus PRIVATE
    $<TARGET_OBJECTS:uavloc_bus_fastdds> $<TARGET_OBJECTS:uavloc_bus_cyclonedds>)
  target_link_libraries(uavloc_bus PRIVATE fastrtps fastcdr CycloneDDS::ddsc)
  target_compile_definitions(uavloc_bus PUBLIC UAVLOC_WITH_DDS=1)
else()
  target_compile_definitions(uavloc_bus PUBLIC UAVLOC_WITH_DDS=0)
endif()
