# pkm_controllers: the control laws of spec §4 behind one interface, and their registry.
# Pure: Eigen only; step() allocates nothing.
pkm_add_library(pkm_controllers
  SOURCES src/parameters.cc src/parameter_estimate.cc src/controller.cc src/hand_over.cc src/baselines.cc
          src/dcal.cc src/rise.cc src/l1.cc src/registry.cc src/starting_gains.cc
          src/plugin_loader.cc
  PUBLIC_DEPS pkm_references
  TEST test/controllers_test.cc test/l1_test.cc)
# Plugins are dlopen()ed (plugin_loader.cc); the installed plugin folder is searched last.
target_link_libraries(pkm_controllers PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(pkm_controllers PRIVATE
  PKM_INSTALLED_PLUGIN_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/pkm_cell/plugins")

if(PKM_BUILD_TESTS)
  # Plugins for the tests (a good one, one for another API, one without the entry point), and
  # the loader's test, which names each file.
  add_library(pkm_test_laws MODULE test/plugins/test_laws.cc)
  target_link_libraries(pkm_test_laws PRIVATE pkm_controllers)
  add_library(pkm_old_api_plugin MODULE test/plugins/old_api.cc)
  target_link_libraries(pkm_old_api_plugin PRIVATE pkm_controllers)
  add_library(pkm_no_entry_plugin MODULE test/plugins/no_entry.cc)
  add_executable(plugin_test test/plugin_test.cc)
  target_link_libraries(plugin_test PRIVATE pkm_controllers pkm_robot_description pkm_testing
                        pkm_test_main
                        $<BUILD_INTERFACE:pkm_warnings>)
  target_compile_definitions(plugin_test PRIVATE
    PKM_TEST_LAWS="$<TARGET_FILE:pkm_test_laws>"
    PKM_OLD_API_PLUGIN="$<TARGET_FILE:pkm_old_api_plugin>"
    PKM_NO_ENTRY_PLUGIN="$<TARGET_FILE:pkm_no_entry_plugin>")
  add_dependencies(plugin_test pkm_test_laws pkm_old_api_plugin pkm_no_entry_plugin)
  gtest_discover_tests(plugin_test DISCOVERY_TIMEOUT 30)
endif()
