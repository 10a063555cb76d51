# Version stamp, install layout and the Debian package (deploy/package.sh runs
# `cpack -G DEB` on a build configured with CMAKE_INSTALL_PREFIX=/usr).
#
# Layout (docs/companion-computer.md):
#   /usr/bin/uavloc, /usr/bin/uavloc-make-pki (deploy/security/make_pki.sh),
#   /usr/bin/uavloc-launch (deploy/launch)
#   /usr/lib/<triplet>/uavloc/libuavloc_nn_kernels.so (+ glibc-hwcaps/<level>/)
#   /usr/lib/uavloc/uavloc-node                 the systemd units' ExecStart
#   /usr/share/uavloc/{deploy/configs,deploy/models,deploy/dds,world/suites}
#       the checkout's layout, so index.tsv's relative paths hold unchanged
#       (common/install_dir.h: <bin>/../share/uavloc)
#   /lib/systemd/system/uavloc-{agent@,world@,trainer}.service
#   /etc/uavloc/uavloc.env                      conffile
#   /usr/share/doc/uavloc/                      copyright, changelog, docs

# --- version: tools/version_info.h, regenerated when the commit changes ---
set(UAVLOC_COMMIT "" CACHE STRING "Commit to stamp (default: git describe of the source tree)")
set(UAVLOC_VERSION_H ${PROJECT_BINARY_DIR}/tools/version_info.h)
add_custom_target(uavloc_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${UAVLOC_VERSION_H}
          -DVERSION=${PROJECT_VERSION} -DCOMMIT=${UAVLOC_COMMIT}
          -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${UAVLOC_VERSION_H}
  COMMENT "Stamping version ${PROJECT_VERSION} and the commit" VERBATIM)
add_dependencies(uavloc uavloc_version)

# --- install rules ---
set_target_properties(uavloc PROPERTIES INSTALL_RPATH ${CMAKE_INSTALL_FULL_LIBDIR}/uavloc)
install(TARGETS uavloc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY deploy/configs deploy/models deploy/dds DESTINATION ${CMAKE_INSTALL_DATADIR}/uavloc/deploy)
install(DIRECTORY world/suites DESTINATION ${CMAKE_INSTALL_DATADIR}/uavloc/world)

# The scripts and units name the checkout's /usr/local install; the package's
# copies name the packaged paths (the same text otherwise).
set(pkg ${PROJECT_BINARY_DIR}/package)
function(uavloc_packaged in out)
  file(READ ${PROJECT_SOURCE_DIR}/${in} text)
  string(REPLACE "/usr/local/" "/usr/" text "${text}")
  string(REPLACE "$here/../../build/uavloc" "/usr/bin/uavloc" text "${text}")
  string(REPLACE "$here/../build/uavloc" "/usr/bin/uavloc" text "${text}")
  string(REPLACE "$here/../configs/" "/usr/share/uavloc/deploy/configs/" text "${text}")
  string(REPLACE "UAVLOC_CONFIG=/etc/uavloc/config.textproto"
                 "UAVLOC_CONFIG=/usr/share/uavloc/deploy/configs/two_drones.textproto" text "${text}")
  file(WRITE ${pkg}/${out} "${text}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${in})
endfunction()
uavloc_packaged(deploy/security/make_pki.sh uavloc-make-pki)
uavloc_packaged(deploy/launch uavloc-launch)
uavloc_packaged(deploy/systemd/uavloc-node uavloc-node)
uavloc_packaged(deploy/systemd/uavloc.env uavloc.env)
foreach(u uavloc-agent@.service uavloc-world@.service uavloc-trainer.service)
  uavloc_packaged(deploy/systemd/${u} ${u})
  install(FILES ${pkg}/${u} DESTINATION /lib/systemd/system)
endforeach()
install(PROGRAMS ${pkg}/uavloc-make-pki ${pkg}/uavloc-launch DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ${pkg}/uavloc-node DESTINATION lib/uavloc)
install(FILES ${pkg}/uavloc.env DESTINATION /etc/uavloc)

# Debian's documentation rules: copyright and a gzipped changelog (gzip -n: no
# time stamp, so two builds of one commit give the same package).
# The changelog's date is the commit's (the same package text for one commit).
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} log -1 --format=%aD
                OUTPUT_VARIABLE UAVLOC_CHANGELOG_DATE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT UAVLOC_CHANGELOG_DATE)
  string(TIMESTAMP UAVLOC_CHANGELOG_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)
endif()
configure_file(${PROJECT_SOURCE_DIR}/deploy/debian/changelog.in ${pkg}/changelog @ONLY)
execute_process(COMMAND gzip -n -9 -f -k ${pkg}/changelog)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/debian/copyright ${pkg}/changelog.gz
              ${PROJECT_SOURCE_DIR}/docs/supervision.md ${PROJECT_SOURCE_DIR}/docs/companion-computer.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# --- the Debian package ---
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME uavloc)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
# The repository's maintainers (its commits' address); override for your own builds.
set(UAVLOC_PACKAGE_MAINTAINER "Uavloc maintainers <maintainers@users.noreply.uavloc.example>"
    CACHE STRING "Maintainer field of the Debian package")
set(CPACK_PACKAGE_CONTACT "${UAVLOC_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "drone swarm radio-target search with recurrent PPO over DDS")
# The extended description (cpack indents it under the summary line).
set(CPACK_PACKAGE_DESCRIPTION "uavloc runs a swarm of drones that find a radio-emitting target in a
GNSS-denied building: a world (simulator), one agent per drone and a
trainer, talking over Fast DDS or Cyclone DDS. This package holds the one
uavloc command, its NN kernels for each instruction-set level, the shipped
models, configs, map suites and DDS profiles, and systemd units for each
process.")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Dependencies come from the shared libraries (dpkg-shlibdeps); the private
# kernels library is found in the build tree. adduser: postinst's system user.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${PROJECT_BINARY_DIR}/lib)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "openssl")
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/deploy/debian/conffiles ${PROJECT_SOURCE_DIR}/deploy/debian/postinst
    ${PROJECT_SOURCE_DIR}/deploy/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
