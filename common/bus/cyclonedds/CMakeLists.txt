# Cyclone DDS backend. idlc (via Cyclone's idlc_generate) writes the C types into
# this directory's build dir; every struct is final, so Cyclone writes XCDR1,
# which Fast DDS 2.9 reads (docs/dds-notes.md).
idlc_generate(TARGET uavloc_idl_cyclone FILES ${UAVLOC_IDL} DEFAULT_EXTENSIBILITY final)

file(GLOB SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(uavloc_bus_cyclonedds OBJECT ${SRCS})
# The interface library adds the generated .c to this object library (only here,
# not to every executable) and its directory to the include path.
target_link_libraries(uavloc_bus_cyclonedds PRIVATE uavloc_idl_cyclone CycloneDDS::ddsc uavloc_proto)
target_include_directories(uavloc_bus_cyclonedds PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
target_compile_options(uavloc_bus_cyclonedds PRIVATE ${UAVLOC_OPT})
set_source_files_properties(${SRCS} PROPERTIES COMPILE_OPTIONS "${UAVLOC_WARNINGS}")
add_dependencies(uavloc_bus_cyclonedds uavloc_proto)
