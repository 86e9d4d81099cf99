flotilla_test(learner_test
  SOURCES compute_threads_test.cc maddpg_trainer_test.cc rate_limiter_test.cc
          replay_table_test.cc
  LIBS flotilla_learner flotilla_actor)
