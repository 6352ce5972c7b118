# The supervisor process: a thin shell that moves DDS messages in and out of SupervisorCore.
# Built beside the other node executables (pkmctl and the system tests find them together).
add_executable(supervisor main.cc supervisor_config.cc conflict_namer.cc)
target_link_libraries(supervisor PRIVATE pkm_supervisor_core pkm_cell_node
                      $<BUILD_INTERFACE:pkm_warnings>)
set_target_properties(supervisor PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/nodes/cell)
install(TARGETS supervisor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
