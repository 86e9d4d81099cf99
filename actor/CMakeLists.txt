# The actor process (Eigen only, never LibTorch): env loop, exploration, batching, weights
# swap, status.
add_library(flotilla_actor STATIC actor.cc exploration.cc rollout.cc transition_batcher.cc)
target_link_libraries(flotilla_actor PUBLIC flotilla_policy flotilla_sim flotilla_dds)
target_compile_options(flotilla_actor PRIVATE ${FLOTILLA_WARNINGS})
