# pkm_report: a run's report from its recording alone — figures drawn by gnuplot, one
# self-contained HTML page (pkmctl report).
pkm_add_library(pkm_report
  SOURCES src/run_data.cc src/plots.cc src/figures.cc src/html_page.cc
  PUBLIC_DEPS pkm_recording pkm_robot_description
  TEST test/report_test.cc)
target_link_libraries(pkm_report PRIVATE nlohmann_json::nlohmann_json OpenSSL::Crypto)
if(PKM_BUILD_TESTS)
  # Real samples: the DDS type support serializes them.
  target_link_libraries(report_test PRIVATE pkm_runtime)
endif()
