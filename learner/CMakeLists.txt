# The learner's pieces; the only folder that includes <torch/torch.h> (in few files).
add_library(flotilla_learner STATIC
  checkpoint.cc compute_threads.cc learner.cc maddpg_trainer.cc networks.cc rate_limiter.cc replay_table.cc)
target_link_libraries(flotilla_learner PUBLIC flotilla_common flotilla_actor flotilla_sim "${TORCH_LIBRARIES}"
                      ${CMAKE_DL_LIBS})
target_compile_options(flotilla_learner PRIVATE ${FLOTILLA_WARNINGS})

# `flotilla bench learner`, linked into the flotilla command (no torch include here).
add_library(flotilla_learner_tools STATIC tools/bench_learner_command.cc tools/train_command.cc)
target_link_libraries(flotilla_learner_tools PUBLIC flotilla_learner CLI11::CLI11)
target_compile_options(flotilla_learner_tools PRIVATE ${FLOTILLA_WARNINGS})

add_executable(flotilla-learner flotilla_learner_main.cc)
target_link_libraries(flotilla-learner PRIVATE flotilla_learner CLI11::CLI11)
target_compile_options(flotilla-learner PRIVATE ${FLOTILLA_WARNINGS})
