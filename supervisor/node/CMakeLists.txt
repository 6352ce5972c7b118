# The supervisor process: a thin shell that moves DDS messages in and out of SupervisorCore.
# Built beside the other node executables (pkmctl and the system tests find them together).
add_library(pkm_supervisor_component STATIC supervisor_component.cc supervisor_config.cc
                                            conflict_namer.cc)  # component.h; nodes/host too
target_include_directories(pkm_supervisor_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pkm_supervisor_component PUBLIC pkm_cell_node PRIVATE pkm_supervisor_core
                      $<BUILD_INTERFACE:pkm_warnings>)
pkm_add_node_program(supervisor pkm-supervisor SOURCES main.cc LIBS pkm_supervisor_component)
