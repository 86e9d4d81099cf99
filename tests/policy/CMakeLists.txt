flotilla_test(policy_test
  SOURCES policy_file_test.cc policy_runtime_test.cc
  LIBS flotilla_policy flotilla_test_support)
