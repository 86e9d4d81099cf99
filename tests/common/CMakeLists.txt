flotilla_test(common_test
  SOURCES json_line_test.cc parallel_for_test.cc rng_test.cc textproto_test.cc
  LIBS flotilla_common flotilla_idl)
