flotilla_test(actor_test
  SOURCES exploration_test.cc policy_runtime_test.cc transition_batcher_test.cc
  LIBS flotilla_actor)
flotilla_test(actor_process_test
  SOURCES actor_process_test.cc
  LIBS flotilla_common flotilla_test_support
  LABELS dds)
add_dependencies(actor_process_test flotilla-actor)
