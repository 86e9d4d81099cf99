# The executables, by role (each folder has its own rule in tests/include_rules_test.cc):
#   process/  the two process mains, their metrics and the shared process set-up;
#   cli/      `flotilla` and its user commands (train supervisor, eval, render, plot, top);
#   bench/    `flotilla bench ...` (the only tools code that may use LibTorch);
#   chaos/    `flotilla soak`, its fault schedule and its books;
#   job/      `flotilla job`: job files, their runner and the results it writes;
#   netns/    network-namespace hosts (the cluster tests, `flotilla soak`, `flotilla bench scale`).
# `flotilla` is the only target that links every part.
add_library(flotilla_process STATIC process/group_flags.cc process/metrics_exporter.cc
            process/process_setup.cc)
target_link_libraries(flotilla_process PUBLIC flotilla_sim flotilla_dds CLI11::CLI11
                      prometheus-cpp::core)
target_compile_options(flotilla_process PRIVATE ${FLOTILLA_WARNINGS})

add_executable(flotilla-actor process/flotilla_actor_main.cc process/actor_metrics.cc)
target_link_libraries(flotilla-actor PRIVATE flotilla_actor flotilla_process
                      nlohmann_json::nlohmann_json)
target_compile_options(flotilla-actor PRIVATE ${FLOTILLA_WARNINGS})

add_executable(flotilla-learner process/flotilla_learner_main.cc process/learner_metrics.cc)
target_link_libraries(flotilla-learner PRIVATE flotilla_learner flotilla_process)
target_compile_options(flotilla-learner PRIVATE ${FLOTILLA_WARNINGS})

# The namespace hosts of the cluster tests, `flotilla soak` and `flotilla bench scale`.
add_library(flotilla_netns STATIC netns/netns_hosts.cc)
target_link_libraries(flotilla_netns PUBLIC flotilla_common flotilla_dds)
target_compile_options(flotilla_netns PRIVATE ${FLOTILLA_WARNINGS})

add_library(flotilla_tools STATIC
  cli/controller_flag.cc cli/dds_config_command.cc cli/eval_command.cc cli/fleet_view.cc
  cli/learning_curve.cc cli/plot_command.cc cli/render_command.cc cli/top_command.cc
  cli/train_command.cc cli/train_supervisor.cc
  bench/bench_actor_command.cc bench/bench_command.cc bench/bench_learn_command.cc
  bench/bench_learner_command.cc bench/update_products.cc
  bench/bench_scale_command.cc bench/bench_transport_command.cc bench/per_second_rate.cc
  chaos/chaos_schedule.cc chaos/soak_account.cc chaos/soak_command.cc
  job/job_command.cc job/job_report.cc job/job_runner.cc job/job_spec.cc)
target_link_libraries(flotilla_tools PUBLIC flotilla_actor flotilla_learner flotilla_netns
                      flotilla_process flotilla_sim_image nlohmann_json::nlohmann_json
                      PkgConfig::CAIRO)
target_compile_options(flotilla_tools PRIVATE ${FLOTILLA_WARNINGS})

add_executable(flotilla cli/flotilla_main.cc)
target_link_libraries(flotilla PRIVATE flotilla_tools)
target_compile_options(flotilla PRIVATE ${FLOTILLA_WARNINGS})
