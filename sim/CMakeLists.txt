# The USV world: scenario, dynamics, assignment, rewards, observations, vectorised env,
# classical controllers. Links the base of common/ only (no DDS, no LibTorch).
add_library(flotilla_sim STATIC
  apf.cc apf_controller.cc assignment.cc comm_graph.cc controller.cc env.cc env_spec.cc evaluate.cc
  observation.cc reward.cc scenario.cc trajectory.cc vec_env.cc)
target_link_libraries(flotilla_sim PUBLIC flotilla_common flotilla_idl)
target_compile_options(flotilla_sim PRIVATE ${FLOTILLA_WARNINGS})
# sqrt never sets errno (the step takes a dozen square roots): without this GCC checks each
# result and keeps a call to sqrtf for negative inputs. Results are the same IEEE roots.
target_compile_options(flotilla_sim PRIVATE -fno-math-errno)

# Pictures of recorded episodes (Cairo), for `flotilla render` and the Python module's
# render(); a library of its own so that the simulator itself needs no Cairo.
add_library(flotilla_sim_image STATIC episode_image.cc)
target_link_libraries(flotilla_sim_image PUBLIC flotilla_sim PkgConfig::CAIRO)
target_compile_options(flotilla_sim_image PRIVATE ${FLOTILLA_WARNINGS})
