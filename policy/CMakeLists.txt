# The exported decentralised policy: file format, Eigen runtime, policy controller. Uses
# sim/ and the base of common/, and the BLAS (OpenBLAS) for its products; never DDS or
# LibTorch.
add_library(flotilla_policy STATIC
  blas_threads.cc policy_controller.cc policy_file.cc policy_runtime.cc random_policy.cc)
target_link_libraries(flotilla_policy PUBLIC flotilla_sim flotilla_common Eigen3::Eigen BLAS::BLAS
                      ${CMAKE_DL_LIBS})
target_compile_options(flotilla_policy PRIVATE ${FLOTILLA_WARNINGS})
