flotilla_test(cli_test SOURCES cli_test.cc LIBS flotilla_policy flotilla_test_support)
add_dependencies(cli_test flotilla)
