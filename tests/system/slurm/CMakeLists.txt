# A real single-node Slurm runs a small campaign (skips, exit 77, where the daemons cannot start).
polibot_add_script_test(test_system_slurm_campaign COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm.sh
  TIMEOUT 240 LABELS "system;no_asan")
set_tests_properties(test_system_slurm_campaign PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
