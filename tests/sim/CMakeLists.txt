flotilla_test(sim_test
  SOURCES apf_controller_test.cc assignment_test.cc comm_graph_test.cc env_test.cc
          mpe_golden_test.cc observation_test.cc reward_test.cc scenario_test.cc
          vec_env_test.cc layout_test.cc square_frame_test.cc test_worlds.cc trajectory_test.cc
  LIBS flotilla_sim)
flotilla_test(sim_image_test SOURCES episode_image_test.cc test_worlds.cc LIBS flotilla_sim_image)

