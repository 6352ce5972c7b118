# pkm_testing: helpers for the test suites only (never linked into a product binary).
add_library(pkm_testing STATIC src/allocation_counter.cc)
target_include_directories(pkm_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pkm_testing PRIVATE $<BUILD_INTERFACE:pkm_warnings>)
