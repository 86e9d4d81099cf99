# The USV world: scenario, dynamics, assignment, rewards, observations, vectorised env,
# classical controllers. Links the base of common/ only (no DDS, no LibTorch).
add_library(flotilla_sim STATIC
  apf_controller.cc assignment.cc comm_graph.cc controller.cc env.cc env_spec.cc evaluate.cc
  observation.cc reward.cc scenario.cc vec_env.cc)
target_link_libraries(flotilla_sim PUBLIC flotilla_common flotilla_idl)
target_compile_options(flotilla_sim PRIVATE ${FLOTILLA_WARNINGS})
# sqrt never sets errno (the step takes a dozen square roots): without this GCC checks each
# result and keeps a call to sqrtf for negative inputs. Results are the same IEEE roots.
target_compile_options(flotilla_sim PRIVATE -fno-math-errno)
