# The executables: `flotilla` (train supervisor, eval, render, bench; the only target that
# links every part), and the two process mains over the shared process set-up.
add_library(flotilla_process STATIC metrics_exporter.cc process_setup.cc)
target_link_libraries(flotilla_process PUBLIC flotilla_sim flotilla_dds CLI11::CLI11
                      prometheus-cpp::core)
target_compile_options(flotilla_process PRIVATE ${FLOTILLA_WARNINGS})

# The namespace hosts of the cluster tests and `flotilla bench scale`.
add_library(flotilla_netns STATIC netns_hosts.cc)
target_link_libraries(flotilla_netns PUBLIC flotilla_common flotilla_dds)
target_compile_options(flotilla_netns PRIVATE ${FLOTILLA_WARNINGS})

add_executable(flotilla-actor flotilla_actor_main.cc actor_metrics.cc)
target_link_libraries(flotilla-actor PRIVATE flotilla_actor flotilla_process
                      nlohmann_json::nlohmann_json)
target_compile_options(flotilla-actor PRIVATE ${FLOTILLA_WARNINGS})

add_executable(flotilla-learner flotilla_learner_main.cc learner_metrics.cc)
target_link_libraries(flotilla-learner PRIVATE flotilla_learner flotilla_process)
target_compile_options(flotilla-learner PRIVATE ${FLOTILLA_WARNINGS})

add_library(flotilla_tools STATIC
  bench_actor_command.cc bench_command.cc bench_learner_command.cc bench_scale_command.cc
  bench_transport_command.cc
  controller_flag.cc dds_config_command.cc eval_command.cc learning_curve.cc plot_command.cc render_command.cc
  fleet_view.cc per_second_rate.cc top_command.cc train_command.cc train_supervisor.cc trajectory.cc
  chaos_schedule.cc soak_account.cc soak_command.cc)
target_link_libraries(flotilla_tools PUBLIC flotilla_actor flotilla_learner flotilla_netns
                      flotilla_process
                      nlohmann_json::nlohmann_json PkgConfig::CAIRO)
target_compile_options(flotilla_tools PRIVATE ${FLOTILLA_WARNINGS})

add_executable(flotilla flotilla_main.cc)
target_link_libraries(flotilla PRIVATE flotilla_tools)
target_compile_options(flotilla PRIVATE ${FLOTILLA_WARNINGS})
