add_library(flotilla_test_support STATIC ${PROJECT_SOURCE_DIR}/tests/support/dds_test_support.cc)
target_include_directories(flotilla_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(flotilla_test_support PUBLIC flotilla_common nlohmann_json::nlohmann_json)
target_compile_definitions(flotilla_test_support PRIVATE
  FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FLOTILLA_BINARY_DIR="${PROJECT_BINARY_DIR}")

flotilla_test(common_test
  SOURCES parallel_for_test.cc rng_test.cc textproto_test.cc checksum_test.cc
          atomic_file_test.cc experiment_test.cc subprocess_test.cc status_test.cc stats_test.cc
          policy_structure_test.cc windowed_rate_test.cc
  LIBS flotilla_common flotilla_idl flotilla_test_support)
add_subdirectory(dds)
