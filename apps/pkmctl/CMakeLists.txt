add_executable(pkmctl main.cc robots_command.cc sim_command.cc)
target_link_libraries(pkmctl PRIVATE pkm_scenarios $<BUILD_INTERFACE:pkm_warnings>)
install(TARGETS pkmctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
