# idl/ -- DDS message types, one IDL for both vendors. Generated code lives in the build tree.
#
#   pkm_msgs    Fast DDS C++ types + PubSubTypes (fastddsgen).  #include <pkm/msg/pkm_msgs.h>
#                                                               #include <pkm/msg/pkm_msgsPubSubTypes.h>
#   pkm_msgs_c  Cyclone DDS C types + descriptors (idlc).       #include "pkm_msgs.h"
include(GNUInstallDirs)
include(${PROJECT_SOURCE_DIR}/cmake/PkmIdl.cmake)

set(PKM_MSGS_IDL ${CMAKE_CURRENT_SOURCE_DIR}/pkm_msgs.idl)

pkm_add_fastdds_idl(TARGET pkm_msgs IDL ${PKM_MSGS_IDL} INCLUDE_PREFIX pkm/msg)
pkm_add_cyclone_idl(TARGET pkm_msgs_c IDL ${PKM_MSGS_IDL})

# The IDL text itself, for consumers that embed it (MCAP `omgidl` schema in the logger).
set_property(TARGET pkm_msgs PROPERTY PKM_IDL_FILES ${PKM_MSGS_IDL})

install(TARGETS pkm_msgs_c EXPORT pkm_cellTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS pkm_msgs EXPORT pkm_cellTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
get_target_property(_pkm_msgs_headers pkm_msgs PKM_IDL_HEADERS)
install(FILES ${_pkm_msgs_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pkm/msg)
install(FILES ${PKM_MSGS_IDL} DESTINATION ${CMAKE_INSTALL_DATADIR}/pkm_cell/idl COMPONENT runtime)

if(PKM_BUILD_TESTS)
  add_subdirectory(test)
endif()

# Configuration schemas (protobuf): scenario files and graph files. One library.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/proto_gen/pkm/config)
add_library(pkm_config_proto scenario.proto graph.proto robot.proto)
protobuf_generate(TARGET pkm_config_proto LANGUAGE cpp
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/proto_gen/pkm/config
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(pkm_config_proto PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/proto_gen>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pkm_config_proto PUBLIC protobuf::libprotobuf)
set_target_properties(pkm_config_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(TARGETS pkm_config_proto EXPORT pkm_cellTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
