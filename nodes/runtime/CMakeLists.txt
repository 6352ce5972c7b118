# pkm_runtime: the one DDS layer every process uses (Fast DDS or Cyclone DDS backend; node code
# sees no vendor type): participants from a named profile, the QoS table, typed writers/readers, the wait-set
# loop with status events, signal-driven shutdown.
pkm_add_library(pkm_runtime
  SOURCES src/qos.cc src/participant.cc src/endpoint.cc src/fastdds_backend.cc
    src/cyclone_backend.cc src/node_loop.cc src/message_traits.cc src/realtime.cc
    src/security_check.cc src/local_delivery.cc
  PUBLIC_DEPS pkm_msgs)
target_link_libraries(pkm_runtime PRIVATE pkm_layout)  # the shipped DDS profiles
# Cyclone's DDS Security plugins (Debian 12: beside libddsc in libddsc0debian/, not on the
# loader's path): their directory, for the participant's security properties.
find_library(PKM_CYCLONE_SECURITY_AUTH dds_security_auth
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian REQUIRED)
get_filename_component(PKM_CYCLONE_SECURITY_DIR "${PKM_CYCLONE_SECURITY_AUTH}" DIRECTORY)
target_compile_definitions(pkm_runtime PRIVATE
  PKM_CYCLONE_SECURITY_DIR="${PKM_CYCLONE_SECURITY_DIR}")
find_package(Threads REQUIRED)
# Cyclone DDS: the backend copies between idlc's C types of the same IDL (pkm_msgs_c) and the
# pkm::msg classes (message_traits.cc).
target_link_libraries(pkm_runtime PUBLIC Threads::Threads PRIVATE pkm_msgs_c)
# libcrypto checks a participant's DDS Security files before the vendor gets them.
target_link_libraries(pkm_runtime PRIVATE OpenSSL::Crypto)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/dds/fastdds_loopback.xml
  ${PROJECT_SOURCE_DIR}/deploy/dds/cyclone_loopback.xml
  DESTINATION ${CMAKE_INSTALL_DATADIR}/pkm_cell/deploy/dds COMPONENT runtime)

if(PKM_BUILD_TESTS)
  # A real second process for the tests: publishes or subscribes JointState on loopback.
  add_executable(runtime_probe test/runtime_probe.cc)
  target_link_libraries(runtime_probe PRIVATE pkm_runtime $<BUILD_INTERFACE:pkm_warnings>)
  add_executable(runtime_test test/runtime_test.cc)
  target_link_libraries(runtime_test PRIVATE pkm_runtime pkm_test_main $<BUILD_INTERFACE:pkm_warnings>)
  target_include_directories(runtime_test PRIVATE ${PROJECT_SOURCE_DIR}/idl/test)
  target_compile_definitions(runtime_test PRIVATE PKM_RUNTIME_PROBE="$<TARGET_FILE:runtime_probe>")
  add_dependencies(runtime_test runtime_probe)
  gtest_discover_tests(runtime_test DISCOVERY_TIMEOUT 30)
  # A generic DDS reader with no compiled-in types (type lookup), for the type-information test.
  add_executable(type_lookup_probe test/type_lookup_probe.cc)
  target_link_libraries(type_lookup_probe PRIVATE CycloneDDS::ddsc $<BUILD_INTERFACE:pkm_warnings>)
  target_compile_definitions(runtime_test PRIVATE PKM_TYPE_LOOKUP_PROBE="$<TARGET_FILE:type_lookup_probe>"
    PKM_CYCLONE_LOOPBACK="${PROJECT_SOURCE_DIR}/deploy/dds/cyclone_loopback.xml")
  add_dependencies(runtime_test type_lookup_probe)
  # The inline-cycle dispatch (a private header), without DDS.
  add_executable(loop_signal_test test/loop_signal_test.cc)
  target_link_libraries(loop_signal_test PRIVATE pkm_test_main Threads::Threads
                        $<BUILD_INTERFACE:pkm_warnings>)
  target_include_directories(loop_signal_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  gtest_discover_tests(loop_signal_test DISCOVERY_TIMEOUT 30)
  # The intra-process delivery's queue and channel (a private header), without DDS.
  add_executable(local_delivery_test test/local_delivery_test.cc src/local_delivery.cc)
  target_link_libraries(local_delivery_test PRIVATE pkm_test_main Threads::Threads
                        $<BUILD_INTERFACE:pkm_warnings>)
  target_include_directories(local_delivery_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  gtest_discover_tests(local_delivery_test DISCOVERY_TIMEOUT 30)
  # Round-trip latency by wake-up variant, next to ddsperf (a benchmark, not a test; see
  # bench/README.md): latency_probe suite
  add_executable(latency_probe test/latency_probe.cc)
  target_link_libraries(latency_probe PRIVATE pkm_runtime $<BUILD_INTERFACE:pkm_warnings>)
  target_compile_definitions(latency_probe PRIVATE
    PKM_DEFAULT_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/fastdds_loopback.xml")
  # Its "cyclone" variants: the same exchange over Cyclone DDS with idlc's C types of our IDL.
  target_link_libraries(latency_probe PRIVATE pkm_msgs_c)
  target_compile_definitions(latency_probe PRIVATE PKM_PROBE_CYCLONE=1)
endif()
