include(GoogleTest)
# One test binary per folder; each test case runs as its own ctest entry (parallel-safe).
function(flotilla_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
  target_compile_options(${name} PRIVATE ${FLOTILLA_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    FLOTILLA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FLOTILLA_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # The user's CYCLONEDDS_URI (a cluster configuration) must not reach the tests or the
  # processes they start: empty means the built-in loopback configuration.
  set(props TIMEOUT ${T_TIMEOUT} ENVIRONMENT "CYCLONEDDS_URI=")
  if(T_LABELS)
    # One label per test: gtest_discover_tests splits a list value apart.
    list(APPEND props LABELS ${T_LABELS})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(policy)
add_subdirectory(actor)
add_subdirectory(learner)
add_subdirectory(tools)
add_subdirectory(deploy)
add_subdirectory(docs)
add_subdirectory(fuzz)

# The layering of ../shared/design.md, held against every #include line.
flotilla_test(include_rules_test SOURCES include_rules_test.cc LIBS flotilla_common)

# The lower layers link no transport and no LibTorch: sim/ and policy/ binaries load
# neither Cyclone DDS nor torch.
add_test(NAME LinkRules.SimAndPolicyLoadNoDdsNorTorch
         COMMAND sh -c "! ldd '$<TARGET_FILE:sim_test>' '$<TARGET_FILE:policy_test>' | grep -E 'libddsc|libtorch|libc10'")
