# One's own control law as a plugin, built against the installed package only:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<where pkm-cell is installed> && cmake --build build
#   ctest --test-dir build
# (pkm-cell's own build also builds it, against its targets, for its tests.)
cmake_minimum_required(VERSION 3.22)
project(my_pd LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(NOT TARGET pkm::pkm_controllers)
  find_package(pkm_cell 0.1 REQUIRED)
endif()

# The plugin: a shared library the cell loads (dlopen) by its file name, libmy_pd.so.
add_library(my_pd MODULE my_pd.cc)
target_link_libraries(my_pd PRIVATE pkm::pkm_controllers)
target_compile_options(my_pd PRIVATE -Wall -Wextra -Wpedantic)

# Its own test: the law loaded as the cell loads it.
find_package(GTest REQUIRED)
enable_testing()
add_executable(my_pd_test my_pd_test.cc)
target_link_libraries(my_pd_test PRIVATE pkm::pkm_controllers pkm::pkm_robot_description
                      GTest::gtest_main)
target_compile_definitions(my_pd_test PRIVATE MY_PD_PLUGIN="$<TARGET_FILE:my_pd>")
add_dependencies(my_pd_test my_pd)
add_test(NAME my_pd_test COMMAND my_pd_test)
