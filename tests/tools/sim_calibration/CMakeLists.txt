# tools/sim_calibration/calibrate_pretension.sh: the shipped belt pretension is the calibration's
# best on its grid; bad arguments exit 2.
polibot_add_script_test(test_tools_sim_calibrate_pretension
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_calibrate_pretension.sh TIMEOUT 300)
