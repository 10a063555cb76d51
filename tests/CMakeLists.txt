include(GoogleTest)
# Unit tests: every tests/*_test.cc goes into one binary, each TEST is its own ctest.
file(GLOB TEST_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(FILTER TEST_SRCS INCLUDE REGEX "${UAVLOC_TEST_FILTER}")
add_executable(uavloc_tests ${TEST_SRCS})
uavloc_target_defaults(uavloc_tests)
target_link_libraries(uavloc_tests PRIVATE uavloc_trainer uavloc_node_runtime uavloc_bus GTest::gtest_main GTest::gmock)
# The shared map of the operator tools lives in the front end; its test builds it in.
target_sources(uavloc_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/map_watch.cc)
target_compile_definitions(uavloc_tests PRIVATE
  UAVLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  UAVLOC_PAPER_MAPS_DIR="${PROJECT_SOURCE_DIR}/world/suites/paper_train")
gtest_discover_tests(uavloc_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()
