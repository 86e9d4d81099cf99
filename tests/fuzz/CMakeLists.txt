# The fuzz targets, built by every build. With FLOTILLA_FUZZ=ON (clang; `deploy/run.sh fuzz`
# builds them in build-fuzz/ with every library instrumented) they link libFuzzer. Otherwise
# corpus_replay_main.cc runs each input once, and the suite replays the seeds and the
# regressions through every target, so a target that no longer compiles fails the build.
if(FLOTILLA_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FLOTILLA_FUZZ needs clang (CC=clang-14 CXX=clang++-14)")
endif()
# FuzzedDataProvider.h is header-only; Debian ships it with clang's runtime libraries. Only
# that header is copied onto the include path: clang's own stddef.h and friends beside it
# would break a GCC build.
file(GLOB _fdp_dirs /usr/lib/llvm-*/lib/clang/*/include)
find_file(FLOTILLA_FDP_HEADER fuzzer/FuzzedDataProvider.h HINTS ${_fdp_dirs})
if(NOT FLOTILLA_FDP_HEADER)
  message(FATAL_ERROR "fuzzer/FuzzedDataProvider.h not found: install libclang-rt-14-dev "
                      "(deploy/run.sh setup does)")
endif()
set(FLOTILLA_FDP_DIR ${CMAKE_CURRENT_BINARY_DIR}/fdp_include)
file(COPY ${FLOTILLA_FDP_HEADER} DESTINATION ${FLOTILLA_FDP_DIR}/fuzzer)

add_custom_target(fuzz_all)
function(flotilla_fuzz name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_include_directories(${name} SYSTEM PRIVATE ${FLOTILLA_FDP_DIR})
  target_compile_options(${name} PRIVATE ${FLOTILLA_WARNINGS})
  if(FLOTILLA_FUZZ)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${name} PRIVATE corpus_replay_main.cc)
  endif()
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
if(FLOTILLA_FUZZ)
  target_link_options(make_fuzz_seeds PRIVATE -fsanitize=address,undefined)
endif()
add_dependencies(fuzz_all make_fuzz_seeds)

# The checkpoint manifest with the parts that do not need LibTorch.
flotilla_fuzz(checkpoint_manifest_fuzz
  SOURCES checkpoint_manifest_fuzz.cc ${PROJECT_SOURCE_DIR}/learner/checkpoint.cc
          ${PROJECT_SOURCE_DIR}/learner/replay_table.cc ${PROJECT_SOURCE_DIR}/learner/rate_limiter.cc
  LIBS flotilla_sim flotilla_common flotilla_idl)
target_compile_definitions(checkpoint_manifest_fuzz PRIVATE
  FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(NOT FLOTILLA_FUZZ)
  # Every target replays its seeds (make_fuzz_seeds writes the binary ones, deploy/configs/
  # holds the text ones) and tests/fuzz/regressions/; the binary parsers also take every
  # other target's seeds, bytes they must refuse without crashing.
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus)
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
  add_test(NAME FuzzReplay.Seeds COMMAND make_fuzz_seeds ${corpus})
  set_tests_properties(FuzzReplay.Seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)
  function(flotilla_fuzz_replay name)
    add_test(NAME FuzzReplay.${name} COMMAND ${name} ${ARGN})
    set_tests_properties(FuzzReplay.${name} PROPERTIES FIXTURES_REQUIRED fuzz_seeds TIMEOUT 300
      ENVIRONMENT "FUZZ_CHECKPOINT_FILES=${corpus}/checkpoint_files")
  endfunction()
  set(configs ${PROJECT_SOURCE_DIR}/deploy/configs)
  flotilla_fuzz_replay(scenario_text_fuzz ${configs})
  flotilla_fuzz_replay(experiment_text_fuzz ${configs})
  foreach(t transition_batch_fuzz policy_weights_fuzz policy_file_fuzz replay_file_fuzz
            ingest_journal_fuzz)
    flotilla_fuzz_replay(${t} ${corpus}/replay_file_fuzz ${corpus}/ingest_journal_fuzz
                         ${corpus}/policy_file_fuzz ${regressions})
  endforeach()
  flotilla_fuzz_replay(checkpoint_manifest_fuzz ${corpus}/checkpoint_manifest_fuzz ${regressions})
endif()
