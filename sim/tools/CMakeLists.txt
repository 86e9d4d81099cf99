# The `flotilla` command: eval, render (Cairo), bench.
add_library(flotilla_tools STATIC
  bench_command.cc controller_flag.cc eval_command.cc render_command.cc trajectory.cc)
target_link_libraries(flotilla_tools PUBLIC flotilla_sim flotilla_actor CLI11::CLI11 PkgConfig::CAIRO)
target_compile_options(flotilla_tools PRIVATE ${FLOTILLA_WARNINGS})

add_executable(flotilla flotilla_main.cc)
target_link_libraries(flotilla PRIVATE flotilla_tools flotilla_actor_tools flotilla_learner_tools)
target_compile_options(flotilla PRIVATE ${FLOTILLA_WARNINGS})
