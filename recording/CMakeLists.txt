# pkm_recording: MCAP files (writer, reader for checks and reports) and the embedded IDL text.
file(READ ${PROJECT_SOURCE_DIR}/idl/pkm_msgs.idl PKM_IDL_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/pkm_msgs.idl)
configure_file(src/idl_text.cc.in ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cc @ONLY)
pkm_add_library(pkm_recording
  SOURCES src/mcap_records.cc src/mcap_writer.cc src/mcap_reader.cc src/mcap_index.cc
          src/mcap_recover.cc src/mcap_series.cc src/run_metadata.cc src/cdr_json.cc ${CMAKE_CURRENT_BINARY_DIR}/idl_text.cc
  TEST test/mcap_test.cc test/mcap_series_test.cc test/cdr_json_test.cc)
# zstd compresses the chunks; zlib's CRC-32 is the one MCAP names.
target_link_libraries(pkm_recording PRIVATE zstd::libzstd_shared ZLIB::ZLIB)
if(PKM_BUILD_TESTS)
  # Real samples: the DDS type support serializes them.
  target_link_libraries(cdr_json_test PRIVATE pkm_runtime)
endif()
