# An application that sends motions to a running pkm-cell, built against the installed package
# only: cmake -S . -B build -DCMAKE_PREFIX_PATH=<where pkm-cell is installed>. (pkm-cell's own
# build also builds it, against its targets, for bench/soak_goals.sh.)
cmake_minimum_required(VERSION 3.22)
project(goal_client LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(NOT TARGET pkm::pkm_client)
  find_package(pkm_cell 0.1 REQUIRED)
endif()

add_executable(goal_client goal_client.cc)
target_link_libraries(goal_client PRIVATE pkm::pkm_client)
target_compile_options(goal_client PRIVATE -Wall -Wextra -Wpedantic)
