flotilla_test(actor_test
  SOURCES exploration_test.cc rollout_test.cc transition_batcher_test.cc
  LIBS flotilla_actor flotilla_test_support)
flotilla_test(actor_process_test
  SOURCES actor_process_test.cc
  LIBS flotilla_dds flotilla_policy flotilla_test_support
  LABELS dds)
add_dependencies(actor_process_test flotilla-actor)
