# pkm_robot_description: robot description files (idl/robot.proto) — loaded, checked field by
# field and as a machine over their workspace — and the shipped robots, loaded by name. The
# shipped files (files/*.pbtxt) are compiled in, so a program finds them wherever it runs; they
# are installed too, as the start of one's own robot file.
set(_robot_files delta veloce dual_v arrow)
set(_entries "")
foreach(robot ${_robot_files})
  set(_file ${CMAKE_CURRENT_SOURCE_DIR}/files/${robot}.pbtxt)
  file(READ ${_file} _text)
  string(APPEND _entries "    {\"${robot}\", R\"pkm_robot(${_text})pkm_robot\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_file})
endforeach()
configure_file(src/shipped_robots.cc.in ${CMAKE_CURRENT_BINARY_DIR}/shipped_robots.cc @ONLY)

pkm_add_library(pkm_robot_description
  SOURCES src/robot_file.cc src/robot_text.cc src/workspace_check.cc src/catalogue.cc
          ${CMAKE_CURRENT_BINARY_DIR}/shipped_robots.cc
  PUBLIC_DEPS pkm_robots pkm_config_proto pkm_config_loader
  TEST test/robot_file_test.cc)
target_include_directories(pkm_robot_description PRIVATE src)
install(DIRECTORY files/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pkm_cell/robots COMPONENT runtime)
if(PKM_BUILD_TESTS)
  target_compile_definitions(robot_file_test PRIVATE
    PKM_ROBOT_FILES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/files")
endif()
