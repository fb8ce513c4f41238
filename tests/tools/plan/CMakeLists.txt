# polibot-plan's command line (progress lines, --downsample, unknown options).
polibot_add_script_test(test_tools_plan_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_plan_cli.sh TIMEOUT 120)
