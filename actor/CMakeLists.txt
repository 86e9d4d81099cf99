# The actor process (Eigen only, never LibTorch): rollout, policy runtime, exploration,
# batching, transition sender, weights client, status.
add_library(flotilla_actor STATIC
  actor.cc exploration.cc learner_status_reader.cc policy_controller.cc policy_runtime.cc rollout.cc status_publisher.cc
  transition_batcher.cc transition_sender.cc weights_client.cc)
target_link_libraries(flotilla_actor PUBLIC flotilla_common flotilla_sim Eigen3::Eigen)
target_compile_options(flotilla_actor PRIVATE ${FLOTILLA_WARNINGS})

add_executable(flotilla-actor flotilla_actor_main.cc)
target_link_libraries(flotilla-actor PRIVATE flotilla_actor CLI11::CLI11)
target_compile_options(flotilla-actor PRIVATE ${FLOTILLA_WARNINGS})

# `flotilla bench actor|transport`, linked into the flotilla command.
add_library(flotilla_actor_tools STATIC tools/bench_actor_command.cc tools/bench_transport_command.cc)
target_link_libraries(flotilla_actor_tools PUBLIC flotilla_actor CLI11::CLI11)
target_compile_options(flotilla_actor_tools PRIVATE ${FLOTILLA_WARNINGS})
