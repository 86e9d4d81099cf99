# The learner's pieces; the only folder that includes <torch/torch.h> (in few files).
add_library(flotilla_learner STATIC compute_threads.cc rate_limiter.cc replay_table.cc)
target_link_libraries(flotilla_learner PUBLIC flotilla_common "${TORCH_LIBRARIES}" ${CMAKE_DL_LIBS})
target_compile_options(flotilla_learner PRIVATE ${FLOTILLA_WARNINGS})
