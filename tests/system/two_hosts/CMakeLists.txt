polibot_add_script_test(test_system_two_hosts COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_two_hosts.sh TIMEOUT 150 LABELS "system;no_asan")
