# deploy/: how a graph maps onto cell machines — each host's DDS configuration (both vendors) and
# its systemd bundle. Pure text generation; the nodes and pkmctl use it, no DDS here.
pkm_add_library(pkm_deploy
  SOURCES src/dds_config.cc src/bundle.cc src/security.cc
  PUBLIC_DEPS pkm_scenarios
  TEST test/deploy_test.cc)
install(DIRECTORY graphs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pkm_cell/deploy/graphs COMPONENT runtime)
if(PKM_BUILD_TESTS)
  target_compile_definitions(deploy_test PRIVATE
    PKM_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/scenarios/test/data"
    PKM_GRAPH_DIR="${CMAKE_CURRENT_SOURCE_DIR}/graphs"
    PKM_NODE_BIN_DIR="${PROJECT_BINARY_DIR}/nodes/cell"
    PKM_TEST_LAWS="$<TARGET_FILE:pkm_test_laws>")  # a graph whose law is a plugin deploys
  add_dependencies(deploy_test plant_server trajectory controller supervisor logger pkm_test_laws)
endif()
