add_executable(pkmctl main.cc)
target_link_libraries(pkmctl PRIVATE pkm_references $<BUILD_INTERFACE:pkm_warnings>)
install(TARGETS pkmctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
