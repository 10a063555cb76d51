# Fast DDS backend. fastddsgen (no -typeobject: it breaks interop with Cyclone,
# see docs/dds-notes.md) writes the C++ types into fastdds_gen/.
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(GEN ${CMAKE_CURRENT_BINARY_DIR}/fastdds_gen)
file(MAKE_DIRECTORY ${GEN})
set(GEN_SRCS ${GEN}/uavloc.cxx ${GEN}/uavlocPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${GEN_SRCS} ${GEN}/uavloc.h ${GEN}/uavlocPubSubTypes.h
  COMMAND ${FASTDDSGEN} -replace -d ${GEN} ${UAVLOC_IDL}
  DEPENDS ${UAVLOC_IDL}
  COMMENT "fastddsgen idl/uavloc.idl -> ${GEN}")

file(GLOB SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(uavloc_bus_fastdds OBJECT ${GEN_SRCS} ${SRCS})
target_include_directories(uavloc_bus_fastdds SYSTEM PRIVATE ${GEN})
target_include_directories(uavloc_bus_fastdds PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
target_link_libraries(uavloc_bus_fastdds PRIVATE fastrtps fastcdr uavloc_proto)
target_compile_options(uavloc_bus_fastdds PRIVATE ${UAVLOC_OPT})
set_source_files_properties(${SRCS} PROPERTIES COMPILE_OPTIONS "${UAVLOC_WARNINGS}")
add_dependencies(uavloc_bus_fastdds uavloc_proto)
