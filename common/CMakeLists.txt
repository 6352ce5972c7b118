# pkm_types: the bounded-size Eigen types every pure library shares (header only).
add_library(pkm_types INTERFACE)
add_library(pkm::types ALIAS pkm_types)
target_include_directories(pkm_types INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pkm_types INTERFACE Eigen3::Eigen)
install(TARGETS pkm_types EXPORT pkm_cellTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_subdirectory(config)
add_subdirectory(layout)

if(PKM_BUILD_TESTS)
  add_subdirectory(testing)
endif()
