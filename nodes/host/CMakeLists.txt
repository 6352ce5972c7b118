# pkm_process: several nodes of a graph in one process (a graph's `process` sections), each a
# component of nodes/cell, plant_server/ or supervisor/node in its own thread (README.md).
add_library(pkm_component_host STATIC component_host.cc process_options.cc)
target_include_directories(pkm_component_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_component_host PUBLIC pkm_cell_components pkm_plant_component
                      pkm_supervisor_component PRIVATE $<BUILD_INTERFACE:pkm_warnings>)
add_executable(pkm_process process_main.cc)
target_link_libraries(pkm_process PRIVATE pkm_component_host $<BUILD_INTERFACE:pkm_warnings>)
# Beside the other nodes: pkmctl (build tree) and the system tests find them there.
set_target_properties(pkm_process PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/nodes/cell)
install(TARGETS pkm_process RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
