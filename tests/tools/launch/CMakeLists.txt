polibot_add_script_test(test_tools_launch COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_launch.sh TIMEOUT 60)
