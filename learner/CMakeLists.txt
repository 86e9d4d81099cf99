# The learner process; the only folder that includes <torch/torch.h> (in few files).
add_library(flotilla_learner STATIC
  best_policy.cc checkpoint.cc compute_threads.cc durable_ingest.cc episode_assembler.cc
  evaluator.cc ingest_journal.cc learner.cc learner_builder.cc learner_group.cc learner_reporter.cc
  maddpg_trainer.cc mlp_pass.cc networks.cc on_policy_loop.cc progress.cc rate_limiter.cc
  reinforce_trainer.cc replay_table.cc shared_maddpg_trainer.cc small_gemm.cc training_loop.cc
  vote_carrier.cc)
target_link_libraries(flotilla_learner PUBLIC flotilla_policy flotilla_sim flotilla_dds
                      nlohmann_json::nlohmann_json "${TORCH_LIBRARIES}" PkgConfig::XSMM BLAS::BLAS
                      ${CMAKE_DL_LIBS})
target_compile_options(flotilla_learner PRIVATE ${FLOTILLA_WARNINGS})
# sqrt never sets errno: without this GCC keeps a call to sqrtf beside each vector square
# root of the Adam step (networks.cc), and that loop does not vectorise.
target_compile_options(flotilla_learner PRIVATE -fno-math-errno)
# c10d's Gloo process group is declared only with USE_C10D_GLOO (Debian's libtorch_cpu
# exports it; libgloo-dev has the headers it includes).
set_source_files_properties(learner_group.cc PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO)
