# The typed bus: interface + in-process backend (always), Fast DDS and Cyclone DDS
# backends (UAVLOC_WITH_DDS). Only files under fastdds/ and cyclonedds/ include
# vendor headers.
file(GLOB BUS_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(BUS_SRCS)
  add_library(uavloc_bus STATIC ${BUS_SRCS})
  uavloc_target_defaults(uavloc_bus)
  target_link_libraries(uavloc_bus PUBLIC uavloc_common)
else()
  add_library(uavloc_bus INTERFACE)
endif()
