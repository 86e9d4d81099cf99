flotilla_test(cli_test SOURCES cli/cli_test.cc LIBS flotilla_policy flotilla_test_support)
add_dependencies(cli_test flotilla flotilla-learner)
flotilla_test(learning_curve_test
  SOURCES cli/learning_curve_test.cc ${PROJECT_SOURCE_DIR}/tools/cli/learning_curve.cc
  LIBS flotilla_common flotilla_test_support)
flotilla_test(per_second_rate_test
  SOURCES bench/per_second_rate_test.cc ${PROJECT_SOURCE_DIR}/tools/bench/per_second_rate.cc
  LIBS flotilla_common)
flotilla_test(update_products_test
  SOURCES bench/update_products_test.cc ${PROJECT_SOURCE_DIR}/tools/bench/update_products.cc
  LIBS flotilla_common)
flotilla_test(group_flags_test
  SOURCES process/group_flags_test.cc ${PROJECT_SOURCE_DIR}/tools/process/group_flags.cc
  LIBS flotilla_common CLI11::CLI11)
flotilla_test(promotion_watch_test SOURCES cli/promotion_watch_test.cc LIBS flotilla_common)
flotilla_test(fleet_view_test
  SOURCES cli/fleet_view_test.cc ${PROJECT_SOURCE_DIR}/tools/cli/fleet_view.cc
  LIBS flotilla_common flotilla_msgs nlohmann_json::nlohmann_json)
flotilla_test(top_process_test SOURCES cli/top_process_test.cc LIBS flotilla_common flotilla_test_support
  nlohmann_json::nlohmann_json LABELS dds)
add_dependencies(top_process_test flotilla flotilla-learner flotilla-actor)
flotilla_test(soak_books_test
  SOURCES chaos/chaos_schedule_test.cc chaos/soak_account_test.cc
          ${PROJECT_SOURCE_DIR}/tools/chaos/chaos_schedule.cc
          ${PROJECT_SOURCE_DIR}/tools/chaos/soak_account.cc
  LIBS flotilla_common flotilla_test_support nlohmann_json::nlohmann_json)
flotilla_test(train_supervisor_test
  SOURCES cli/train_supervisor_test.cc ${PROJECT_SOURCE_DIR}/tools/cli/train_supervisor.cc
  LIBS flotilla_learner flotilla_test_support)
flotilla_test(job_test
  SOURCES job/job_spec_test.cc job/job_report_test.cc
          ${PROJECT_SOURCE_DIR}/tools/job/job_spec.cc ${PROJECT_SOURCE_DIR}/tools/job/job_report.cc
  LIBS flotilla_common flotilla_idl flotilla_test_support nlohmann_json::nlohmann_json)
flotilla_test(job_command_test SOURCES job/job_command_test.cc
  LIBS flotilla_common flotilla_test_support nlohmann_json::nlohmann_json LABELS dds)
add_dependencies(job_command_test flotilla flotilla-learner flotilla-actor)
flotilla_test(bench_learn_test SOURCES bench/bench_learn_test.cc
  LIBS flotilla_common flotilla_test_support nlohmann_json::nlohmann_json LABELS dds)
add_dependencies(bench_learn_test flotilla flotilla-learner flotilla-actor)
