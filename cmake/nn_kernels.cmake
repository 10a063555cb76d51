# The hot NN kernels (common/nn: the LSTM and heads forward / backward, the PPO
# loss gradient, Adam) as one shared library, libuavloc_nn_kernels.so, built once
# per x86-64 level (docs/companion-computer.md, "One binary for every CPU").
#
# Why a shared library per level and not GCC target_clones: Eigen picks its
# packet type (SSE / AVX / AVX-512) with the preprocessor, so a clone of a
# function compiled for AVX2 would still run Eigen's SSE kernels. Whole builds
# of the library per level do get Eigen's wide kernels, and glibc's loader
# already is the dispatch table: of <libdir>/glibc-hwcaps/x86-64-v4/,
# x86-64-v3/ and <libdir>/ it loads the first the CPU supports (ld.so(8),
# glibc >= 2.33). The rest of the program stays baseline x86-64.
#
# What makes the copies interchangeable (one ABI):
#  - EIGEN_MAX_ALIGN_BYTES / EIGEN_MAX_STATIC_ALIGN_BYTES = 64 in every
#    translation unit of the project (set in CMakeLists.txt): otherwise a
#    matrix allocated by the AVX build (Eigen's own aligned malloc) and freed by
#    the baseline code (plain free, its alignment being 16) corrupts the heap;
#  - the library exports only uavloc::* (nn_kernels.map) and binds its own
#    symbols (-Bsymbolic): its Eigen instantiations never resolve to the
#    executable's baseline copies, nor the executable's to the library's.
#
# UAVLOC_NN_LEVELS: the levels built beside baseline. Default "x86-64-v3;x86-64-v4"
# on x86-64 without UAVLOC_NATIVE; empty with UAVLOC_NATIVE (a variant would be
# preferred by the loader over the native build) and on other architectures.
file(GLOB UAVLOC_NN_ALL CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/common/nn/*.cc)
set(UAVLOC_NN_KERNEL_SRCS ${UAVLOC_NN_ALL})
# serialize.cc (the checkpoint protobuf) and gradient_step.cc (keeps a copy of
# the learner config) need the generated protobuf code, which must exist once
# in a process (its descriptors register globally): they stay in the static
# library, in the executable. The kernels read config fields through inline
# accessors only (-Wl,--no-undefined below proves it).
set(uavloc_nn_static_regex ".*/(serialize|gradient_step)\\.cc$")
list(FILTER UAVLOC_NN_KERNEL_SRCS EXCLUDE REGEX "${uavloc_nn_static_regex}")
set(UAVLOC_NN_REST ${UAVLOC_NN_ALL})
list(FILTER UAVLOC_NN_REST INCLUDE REGEX "${uavloc_nn_static_regex}")

if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND NOT UAVLOC_NATIVE)
  set(uavloc_nn_levels_default "x86-64-v3;x86-64-v4")
  set(uavloc_nn_base_level "x86-64")
else()
  set(uavloc_nn_levels_default "")
  if(UAVLOC_NATIVE)
    set(uavloc_nn_base_level "native")
  else()
    set(uavloc_nn_base_level "${CMAKE_SYSTEM_PROCESSOR}")
  endif()
endif()
set(UAVLOC_NN_LEVELS "${uavloc_nn_levels_default}" CACHE STRING
    "x86-64 levels of the NN kernels built beside baseline (glibc-hwcaps)")

# Adam's step, element by element, is the plain float formula on every level
# and at every address: no fused multiply-add, which GCC would otherwise form
# on v3 / v4 in Eigen's packet loop and in its scalar peel and tail alike,
# but which nothing guarantees it forms in both the same way (its square root
# is exact in both: adam.cc). A solo agent's local step must equal the
# trainer's bit for bit although their buffers start at other addresses
# (tests/local_step_test.cc).
set_source_files_properties(${PROJECT_SOURCE_DIR}/common/nn/adam.cc PROPERTIES
                            COMPILE_OPTIONS -ffp-contract=off)

# One copy of the kernels: `level` is what `uavloc --version` reports.
function(uavloc_nn_kernels target level outdir)
  add_library(${target} SHARED ${UAVLOC_NN_KERNEL_SRCS})
  uavloc_target_defaults(${target})
  target_compile_definitions(${target} PRIVATE UAVLOC_KERNEL_LEVEL="${level}")
  target_link_libraries(${target} PUBLIC Eigen3::Eigen)
  # The generated config headers, not the library (see above).
  add_dependencies(${target} uavloc_proto)
  target_include_directories(${target} PUBLIC
    $<TARGET_PROPERTY:protobuf::libprotobuf,INTERFACE_INCLUDE_DIRECTORIES>)
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME uavloc_nn_kernels
    LIBRARY_OUTPUT_DIRECTORY ${outdir}
    POSITION_INDEPENDENT_CODE ON
    LINK_DEPENDS ${PROJECT_SOURCE_DIR}/cmake/nn_kernels.map)
  target_link_options(${target} PRIVATE
    -Wl,--version-script=${PROJECT_SOURCE_DIR}/cmake/nn_kernels.map -Wl,-Bsymbolic
    -Wl,--no-undefined)
endfunction()

uavloc_nn_kernels(uavloc_nn_kernels "${uavloc_nn_base_level}" ${PROJECT_BINARY_DIR}/lib)
foreach(level ${UAVLOC_NN_LEVELS})
  string(REPLACE "-" "_" t "uavloc_nn_kernels_${level}")
  uavloc_nn_kernels(${t} "${level}" ${PROJECT_BINARY_DIR}/lib/glibc-hwcaps/${level})
  # GCC 12 warns inside its own AVX-512 intrinsics headers (Eigen's rsqrt path).
  target_compile_options(${t} PRIVATE -march=${level} -Wno-maybe-uninitialized -Wno-uninitialized)
  # Built whenever the baseline is, so a test or a package never meets a stale level.
  add_dependencies(uavloc_nn_kernels ${t})
  install(TARGETS ${t} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/uavloc/glibc-hwcaps/${level})
endforeach()
install(TARGETS uavloc_nn_kernels LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/uavloc)

# What the rest of the project links: the kernels plus the checkpoint I/O.
add_library(uavloc_nn STATIC ${UAVLOC_NN_REST})
uavloc_target_defaults(uavloc_nn)
target_link_libraries(uavloc_nn PUBLIC uavloc_nn_kernels uavloc_proto Eigen3::Eigen)
