# Tests of the generated message types. No DDS participant is created: no network traffic.

# Fast DDS type support: CDR round trips, type names, keys, sizes.
add_executable(msgs_test msgs_test.cc)
target_link_libraries(msgs_test PRIVATE pkm_msgs pkm_warnings pkm_test_main)
gtest_discover_tests(msgs_test)

# Same IDL through Cyclone's idlc: same type names, keys and XCDR1 bytes as Fast DDS.
add_executable(msgs_cyclone_test msgs_cyclone_test.cc cyclone_cdr.cc)
target_link_libraries(msgs_cyclone_test PRIVATE pkm_msgs pkm_msgs_c pkm_warnings pkm_test_main)
gtest_discover_tests(msgs_cyclone_test)
