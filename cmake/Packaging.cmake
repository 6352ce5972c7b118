# The Debian packages, by CPack's DEB generator from the install rules (`scripts/package`):
#   pkm-cell      the programs (pkmctl, pkm-plant-server, pkm-supervisor, pkm-controller,
#                 pkm-trajectory, pkm-logger, pkm-process) and the files they read
#                 (share/pkm_cell: DDS profiles, graphs, scenarios, robots, the IDL);
#                 Depends computed by dpkg-shlibdeps from the programs.
#   pkm-cell-dev  the headers, static libraries and CMake package (find_package(pkm_cell)),
#                 for control-law plugins and one's own clients; Depends on pkm-cell of the
#                 same version and the -dev packages its headers include.
# CPack and not dpkg-buildpackage: the install rules are already the one list of what is
# installed (the installed-package test builds the examples against them); CPack turns that
# list into packages, where a debian/ folder would describe it a second time.
set(CPACK_GENERATOR DEB)
# CPack packages what is built; it does not build first (`make preinstall`): scripts/package builds
# before, and the package test must not rebuild the tree under the other tests.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)
set(CPACK_PACKAGE_NAME pkm-cell)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
# Each package's description: its first line the synopsis (so no CPACK_PACKAGE_DESCRIPTION_SUMMARY,
# which CPack would put before it a second time).
set(CPACK_PACKAGE_CONTACT "pkm-cell maintainers <maintainers@users.noreply.pkmcell.example>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # pkm-cell_0.1.0_amd64.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://pkm-cell.org")

set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME pkm-cell)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
# pkmctl report (and the report pkmctl launch leaves) draws its figures with gnuplot.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "gnuplot-nox")
set(CPACK_DEBIAN_RUNTIME_DESCRIPTION
  "DDS-based real-time control cell for parallel robots
A distributed control stack for parallel kinematic machines (Delta, VELOCE,
Dual-V, ARROW and one's own robot from a description file) with adaptive
controllers (DCAL, RISE, adaptive RISE, L1 and variants). Every loop stage is
a process on typed DDS topics (Fast DDS or Cyclone DDS); a safety supervisor
checks every effort before it reaches the drives.")

set(CPACK_DEBIAN_DEV_PACKAGE_NAME pkm-cell-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
  "pkm-cell (= ${PROJECT_VERSION}), libeigen3-dev, libprotobuf-dev, libspdlog-dev, libfastrtps-dev, libfastcdr-dev, cyclonedds-dev, libssl-dev, libzstd-dev, zlib1g-dev, nlohmann-json3-dev")
set(CPACK_DEBIAN_DEV_DESCRIPTION
  "pkm-cell: headers, static libraries and CMake package
What a project outside pkm-cell builds against (find_package(pkm_cell)): its
own control law as a plugin the cell's controller node loads, or a program
that sends the cell motions.")

# Debian's documentation files of each package: the copyright and the changelog (gzip -9n, as
# Debian policy has it). The changelog's newest entry is the project's version, or nothing builds.
file(STRINGS ${PROJECT_SOURCE_DIR}/deploy/package/changelog _newest LIMIT_COUNT 1)
if(NOT _newest MATCHES "^pkm-cell \\(${PROJECT_VERSION}\\) ")
  message(FATAL_ERROR "deploy/package/changelog:1: expected the newest entry to be "
                      "pkm-cell (${PROJECT_VERSION}), found: ${_newest}")
endif()
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/package/changelog.gz
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/package
  COMMAND gzip -9n -c ${PROJECT_SOURCE_DIR}/deploy/package/changelog > ${PROJECT_BINARY_DIR}/package/changelog.gz
  DEPENDS ${PROJECT_SOURCE_DIR}/deploy/package/changelog VERBATIM)
add_custom_target(pkm_package_changelog ALL DEPENDS ${PROJECT_BINARY_DIR}/package/changelog.gz)
foreach(component runtime dev)
  set(_package pkm-cell)
  if(component STREQUAL dev)
    set(_package pkm-cell-dev)
  endif()
  install(FILES ${PROJECT_SOURCE_DIR}/deploy/package/copyright ${PROJECT_BINARY_DIR}/package/changelog.gz
    DESTINATION ${CMAKE_INSTALL_DOCDIR}/../${_package} COMPONENT ${component})
endforeach()
include(CPack)
