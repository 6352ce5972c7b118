# pkm-process: several nodes of a graph in one process (a graph's `process` sections), each a
# component of nodes/cell, plant_server/ or supervisor/node in its own thread (README.md).
add_library(pkm_component_host STATIC component_host.cc process_options.cc)
target_include_directories(pkm_component_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_component_host PUBLIC pkm_cell_components pkm_plant_component
                      pkm_supervisor_component PRIVATE $<BUILD_INTERFACE:pkm_warnings>)
pkm_add_node_program(pkm_process pkm-process SOURCES process_main.cc LIBS pkm_component_host)
