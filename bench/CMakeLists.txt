# One benchmark binary per bench/*.cc; each prints its own figures.
file(GLOB BENCH_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(src ${BENCH_SRCS})
  get_filename_component(n ${src} NAME_WE)
  add_executable(${n} ${src})
  uavloc_target_defaults(${n})
  target_link_libraries(${n} PRIVATE uavloc_trainer uavloc_node_runtime uavloc_bus benchmark::benchmark)
endforeach()
