# pkm_add_library(<name> SOURCES <files…> [PUBLIC_DEPS <targets…>] [TEST <x_test.cc…>])
# One way to declare a project library: include/ as its public headers (installed), warnings on,
# exported in pkm_cellTargets, and one GoogleTest executable per test file (named after it),
# linked with pkm_testing (allocation counter).
function(pkm_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;TEST" ${ARGN})
  add_library(${name} ${ARG_SOURCES})
  add_library(pkm::${name} ALIAS ${name})  # the installed package's name, inside the tree too
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # BUILD_INTERFACE: pkm_warnings is a build-only flag set and must not enter the install export.
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE $<BUILD_INTERFACE:pkm_warnings>)
  install(TARGETS ${name} EXPORT pkm_cellTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  if(PKM_BUILD_TESTS)
    foreach(test_source ${ARG_TEST})
      get_filename_component(test_name ${test_source} NAME_WE)
      add_executable(${test_name} ${test_source})
      target_link_libraries(${test_name} PRIVATE ${name} pkm_testing pkm_test_main
                            $<BUILD_INTERFACE:pkm_warnings>)
      gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 30)
    endforeach()
  endif()
endfunction()

# pkm_add_node_program(<target> <program name> SOURCES <files…> LIBS <targets…>)
# One way to declare a node program: built into the one build-tree folder where pkmctl and the
# system tests find every node (build/nodes/cell), named as installed on the PATH
# (pkm-plant-server, …: scenarios::program_name), installed in the runtime package.
function(pkm_add_node_program target program)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} $<BUILD_INTERFACE:pkm_warnings>)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${program}
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/nodes/cell)
  install(TARGETS ${target} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endfunction()
