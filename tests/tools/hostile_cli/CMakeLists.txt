# Hostile command lines of the tools and processes (issue 16).
polibot_add_script_test(test_cli_hostile
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_hostile.sh TIMEOUT 120)
