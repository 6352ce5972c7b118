# plant_server: the simulated PKM's process, a thin shell that moves DDS messages to and from
# its pure parts (drives/: the drive-bridge seam and the simulated drives; loop/: pacing and
# reports).
add_subdirectory(drives)
add_subdirectory(loop)

add_library(pkm_plant_component STATIC plant_component.cc)  # component.h; nodes/host hosts it too
target_include_directories(pkm_plant_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_plant_component PUBLIC pkm_cell_node PRIVATE pkm_plant_drives
                      pkm_plant_loop $<BUILD_INTERFACE:pkm_warnings>)
pkm_add_node_program(plant_server pkm-plant-server SOURCES main.cc LIBS pkm_plant_component)

if(PKM_BUILD_TESTS)
  # The process's message mapping (no DDS participant).
  add_executable(plant_messages_test test/plant_messages_test.cc)
  target_include_directories(plant_messages_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(plant_messages_test PRIVATE pkm_plant_drives pkm_plant_loop pkm_msgs pkm_test_main
                        $<BUILD_INTERFACE:pkm_warnings>)
  gtest_discover_tests(plant_messages_test DISCOVERY_TIMEOUT 30)
endif()
