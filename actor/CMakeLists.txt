# The actor process's pieces (Eigen only, never LibTorch): exploration so far.
add_library(flotilla_actor STATIC exploration.cc)
target_link_libraries(flotilla_actor PUBLIC flotilla_common flotilla_sim Eigen3::Eigen)
target_compile_options(flotilla_actor PRIVATE ${FLOTILLA_WARNINGS})
