polibot_add_script_test(test_system_hil_vcan COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_hil.sh TIMEOUT 330 LABELS "system;no_asan")
set_tests_properties(test_system_hil_vcan PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
