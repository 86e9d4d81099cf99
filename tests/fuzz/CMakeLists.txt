# libFuzzer targets (FLOTILLA_FUZZ=ON with clang; `deploy/run.sh fuzz` builds them in
# build-fuzz/ with every library instrumented). Seed corpora: corpus/<target>/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FLOTILLA_FUZZ needs clang (CC=clang-14 CXX=clang++-14)")
endif()

add_custom_target(fuzz_all)
function(flotilla_fuzz name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_options(${name} PRIVATE ${FLOTILLA_WARNINGS})
  add_dependencies(fuzz_all ${name})
endfunction()

flotilla_fuzz(scenario_text_fuzz SOURCES scenario_text_fuzz.cc LIBS flotilla_sim)
flotilla_fuzz(experiment_text_fuzz SOURCES experiment_text_fuzz.cc LIBS flotilla_common)
flotilla_fuzz(transition_batch_fuzz SOURCES transition_batch_fuzz.cc LIBS flotilla_dds)
flotilla_fuzz(policy_weights_fuzz SOURCES policy_weights_fuzz.cc LIBS flotilla_dds flotilla_policy)
flotilla_fuzz(policy_file_fuzz SOURCES policy_file_fuzz.cc LIBS flotilla_policy)
# The replay table's file format without the rest of the learner (which links LibTorch).
flotilla_fuzz(replay_file_fuzz
  SOURCES replay_file_fuzz.cc ${PROJECT_SOURCE_DIR}/learner/replay_table.cc
  LIBS flotilla_common flotilla_idl)

# The ingest journal (learner/ingest_journal.cc) with the batch validation it calls.
flotilla_fuzz(ingest_journal_fuzz
  SOURCES ingest_journal_fuzz.cc ${PROJECT_SOURCE_DIR}/learner/ingest_journal.cc
  LIBS flotilla_dds)

add_executable(make_fuzz_seeds make_fuzz_seeds.cc ${PROJECT_SOURCE_DIR}/learner/replay_table.cc
  ${PROJECT_SOURCE_DIR}/learner/checkpoint.cc ${PROJECT_SOURCE_DIR}/learner/rate_limiter.cc
  ${PROJECT_SOURCE_DIR}/learner/ingest_journal.cc)
target_link_libraries(make_fuzz_seeds PRIVATE flotilla_policy flotilla_sim flotilla_dds
  flotilla_common flotilla_idl)
target_compile_definitions(make_fuzz_seeds PRIVATE FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_options(make_fuzz_seeds PRIVATE -fsanitize=address,undefined)
add_dependencies(fuzz_all make_fuzz_seeds)

# The checkpoint manifest with the parts that do not need LibTorch.
flotilla_fuzz(checkpoint_manifest_fuzz
  SOURCES checkpoint_manifest_fuzz.cc ${PROJECT_SOURCE_DIR}/learner/checkpoint.cc
          ${PROJECT_SOURCE_DIR}/learner/replay_table.cc ${PROJECT_SOURCE_DIR}/learner/rate_limiter.cc
  LIBS flotilla_sim flotilla_common flotilla_idl)
target_compile_definitions(checkpoint_manifest_fuzz PRIVATE
  FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
