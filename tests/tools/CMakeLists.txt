flotilla_test(cli_test SOURCES cli_test.cc LIBS flotilla_policy flotilla_test_support)
add_dependencies(cli_test flotilla flotilla-learner)
flotilla_test(learning_curve_test
  SOURCES learning_curve_test.cc ${PROJECT_SOURCE_DIR}/tools/learning_curve.cc
  LIBS flotilla_common flotilla_test_support)
flotilla_test(per_second_rate_test
  SOURCES per_second_rate_test.cc ${PROJECT_SOURCE_DIR}/tools/per_second_rate.cc
  LIBS flotilla_common)
flotilla_test(promotion_watch_test SOURCES promotion_watch_test.cc LIBS flotilla_common)
flotilla_test(fleet_view_test
  SOURCES fleet_view_test.cc ${PROJECT_SOURCE_DIR}/tools/fleet_view.cc
  LIBS flotilla_common flotilla_msgs nlohmann_json::nlohmann_json)
flotilla_test(top_process_test SOURCES top_process_test.cc LIBS flotilla_common flotilla_test_support
  nlohmann_json::nlohmann_json LABELS dds)
add_dependencies(top_process_test flotilla flotilla-learner flotilla-actor)
flotilla_test(soak_books_test
  SOURCES chaos_schedule_test.cc soak_account_test.cc ${PROJECT_SOURCE_DIR}/tools/chaos_schedule.cc
          ${PROJECT_SOURCE_DIR}/tools/soak_account.cc
  LIBS flotilla_common flotilla_test_support nlohmann_json::nlohmann_json)
flotilla_test(train_supervisor_test
  SOURCES train_supervisor_test.cc ${PROJECT_SOURCE_DIR}/tools/train_supervisor.cc
  LIBS flotilla_learner)
