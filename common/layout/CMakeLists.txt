# pkm_layout: where a program of the project finds the files it ships (DDS profiles, graphs,
# scenarios). The installed share folder mirrors the source tree's layout, so one relative path
# names a shipped file in both, and a graph's relative scenario path holds in both.
pkm_add_library(pkm_layout
  SOURCES src/layout.cc
  TEST test/layout_test.cc)
# The Debian package installs into /usr (cmake/Packaging.cmake), `cmake --install` into the
# configured prefix: a program of another project looks in both.
target_compile_definitions(pkm_layout PRIVATE
  PKM_VERSION="${PROJECT_VERSION}"
  PKM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PKM_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/pkm_cell"
  PKM_PACKAGE_DATA_DIR="/usr/${CMAKE_INSTALL_DATADIR}/pkm_cell"
  PKM_INSTALL_DATA_SUBDIR="${CMAKE_INSTALL_DATADIR}/pkm_cell")
if(PKM_BUILD_TESTS)
  target_compile_definitions(layout_test PRIVATE PKM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
