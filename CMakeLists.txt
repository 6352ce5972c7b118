cmake_minimum_required(VERSION 3.25)
project(pkm_cell VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The libraries go into control-law plugins (shared objects built against the installed package,
# controllers/plugin.h): every object is position independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# The real-time path is small dense linear algebra: -O3 lets Eigen unroll and vectorise it, and
# -fno-math-errno lets sqrt inline (nothing here reads errno). Measured by bench/sim_bench.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG" CACHE STRING "" FORCE)
add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fno-math-errno>)

option(PKM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PKM_BUILD_BENCH "Build the Google Benchmark programs under bench/" ON)

# Every dependency through find_package (all Debian 12 packages; scripts/setup installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(Protobuf REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)  # pkmctl's JSON output
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # DDS Security files; the report's base64
find_package(zstd REQUIRED)  # the recordings' compressed MCAP chunks
find_package(ZLIB REQUIRED)  # their CRC-32
if(PKM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
endif()
if(PKM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# Warnings on for our own targets only (generated code is compiled with its own settings).
add_library(pkm_warnings INTERFACE)
target_compile_options(pkm_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  # GCC 12 reports false array-bounds / maybe-uninitialized positives inside Eigen's SSE code for
  # bounded-dynamic matrices (storage inline, size checked at run time).
  -Wno-array-bounds -Wno-maybe-uninitialized
  # GCC 12 at -O3: a false -Wrestrict inside std::string (GCC bug 105651).
  -Wno-restrict)

include(GNUInstallDirs)
# Two install components, the two Debian packages (cmake/Packaging.cmake): `runtime` (the
# programs and the files they read: pkm-cell) and, by default, `dev` (headers, static libraries,
# the CMake package: pkm-cell-dev).
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME dev)
include(cmake/PkmLibrary.cmake)

add_subdirectory(common)
add_subdirectory(idl)
add_subdirectory(robots)
add_subdirectory(trajectory)
add_subdirectory(references)
add_subdirectory(motions)
add_subdirectory(controllers)
add_subdirectory(sim)
add_subdirectory(supervisor)
add_subdirectory(scenarios)
add_subdirectory(recording)
add_subdirectory(report)
add_subdirectory(deploy)
add_subdirectory(nodes/runtime)
add_subdirectory(client)
add_subdirectory(nodes/cell)
add_subdirectory(plant_server)
add_subdirectory(nodes/host)
add_subdirectory(apps/pkmctl)
if(PKM_BUILD_TESTS)
  add_subdirectory(tests)  # the system tests
endif()
if(PKM_BUILD_BENCH)
  add_subdirectory(bench)
  add_subdirectory(examples/goal_client)  # its soak (bench/soak_goals.sh) runs it from the tree
endif()
if(PKM_BUILD_TESTS)
  add_subdirectory(examples/controller_plugin)  # the plugin the system tests swap in
endif()

# Installed package: find_package(pkm_cell) gives pkm::pkm_robots, pkm::pkm_trajectory, …
include(CMakePackageConfigHelpers)
install(EXPORT pkm_cellTargets NAMESPACE pkm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pkm_cell)
configure_package_config_file(cmake/pkm_cellConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/pkm_cellConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pkm_cell)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pkm_cellConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pkm_cellConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/pkm_cellConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pkm_cell)
include(cmake/Packaging.cmake)
