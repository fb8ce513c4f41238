polibot_add_gtest(test_sim
  test_simulation.cpp
  LIBS polibot_sim polibot_can_bus polibot_can_codec polibot_core
  TIMEOUT 300)
polibot_add_script_test(test_sim_validate_reduced
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/validate_reduced.sh
  TIMEOUT 300)
polibot_add_script_test(test_sim_cli_lockstep_determinism
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_determinism.sh
  TIMEOUT 120)
polibot_add_gtest(test_sim_bus test_sim_bus.cpp
  LIBS polibot_can_bus polibot_can_codec
  NETNS TIMEOUT 60)
add_dependencies(test_sim_bus polibot-sim)
polibot_add_script_test(test_sim_signal_stop
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sim_signal_stop.sh
  TIMEOUT 60)
polibot_add_script_test(test_sim_cli_site_params
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/site_params.sh
  TIMEOUT 60)
polibot_add_script_test(test_sim_validate_incomplete
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/validate_incomplete.sh
  TIMEOUT 300)
polibot_add_gtest(test_sim_validation_verdicts test_validation_verdicts.cpp
  LIBS polibot_sim TIMEOUT 30)
polibot_add_gtest(test_sim_validation_phases test_validation_phases.cpp
  LIBS polibot_sim TIMEOUT 30)
