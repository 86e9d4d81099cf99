add_library(flotilla_test_support STATIC ${PROJECT_SOURCE_DIR}/tests/support/dds_test_support.cc)
target_include_directories(flotilla_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(flotilla_test_support PRIVATE
  FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FLOTILLA_BINARY_DIR="${PROJECT_BINARY_DIR}")

flotilla_test(common_test
  SOURCES json_line_test.cc parallel_for_test.cc rng_test.cc textproto_test.cc
          checksum_test.cc policy_codec_test.cc policy_file_test.cc
          atomic_file_test.cc experiment_test.cc
  LIBS flotilla_common flotilla_idl flotilla_test_support)
flotilla_test(dds_test
  SOURCES transition_ingest_test.cc loopback_only_test.cc
  LIBS flotilla_common flotilla_test_support
  LABELS dds)
