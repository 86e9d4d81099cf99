flotilla_test(cli_test SOURCES cli_test.cc LIBS flotilla_policy flotilla_test_support)
add_dependencies(cli_test flotilla)
flotilla_test(learning_curve_test
  SOURCES learning_curve_test.cc ${PROJECT_SOURCE_DIR}/tools/learning_curve.cc
  LIBS flotilla_common flotilla_test_support)
flotilla_test(promotion_watch_test SOURCES promotion_watch_test.cc LIBS flotilla_common)
