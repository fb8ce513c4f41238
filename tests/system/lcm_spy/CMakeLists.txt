polibot_add_script_test(test_system_lcm_spy COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_lcm_spy.sh NETNS TIMEOUT 120 LABELS "system;no_asan")
set_tests_properties(test_system_lcm_spy PROPERTIES SKIP_RETURN_CODE 77)
