flotilla_test(learner_test
  SOURCES best_policy_test.cc compute_threads_test.cc learner_test.cc maddpg_trainer_test.cc
          rate_limiter_test.cc
          replay_table_test.cc checkpoint_test.cc training_loop_test.cc progress_test.cc
          evaluator_test.cc episode_assembler_test.cc reinforce_trainer_test.cc
          ingest_journal_test.cc mlp_pass_test.cc shared_maddpg_trainer_test.cc set_actor_test.cc
          small_gemm_test.cc
  LIBS flotilla_learner flotilla_test_support)
# Two real processes (the test and a forked peer) in one Gloo group on loopback.
flotilla_test(learner_group_test
  SOURCES learner_group_test.cc
  LIBS flotilla_learner flotilla_test_support)
flotilla_test(learner_process_test
  SOURCES learner_process_test.cc learner_group_process_test.cc
  LIBS flotilla_dds flotilla_policy flotilla_test_support
  LABELS dds)
add_dependencies(learner_process_test flotilla-learner flotilla-actor)
# Minutes of training: labelled long (skip with ctest -LE long).
flotilla_test(learner_training_test
  SOURCES learner_training_test.cc
  LIBS flotilla_dds flotilla_policy flotilla_test_support
  LABELS long
  TIMEOUT 900)
add_dependencies(learner_training_test flotilla flotilla-learner flotilla-actor)
# A Learner in this process, destroyed while a writer streams batches at it.
flotilla_test(learner_shutdown_test
  SOURCES learner_shutdown_test.cc
  LIBS flotilla_learner flotilla_test_support
  LABELS dds)
