flotilla_test(cli_test SOURCES cli_test.cc LIBS flotilla_common)
add_dependencies(cli_test flotilla)
