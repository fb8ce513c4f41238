polibot_add_script_test(test_system_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh TIMEOUT 420 LABELS "system;no_asan")
