polibot_add_script_test(test_system_replay COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_replay.sh TIMEOUT 300 LABELS system)
polibot_add_script_test(test_system_replay_hostile COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_replay_hostile.sh TIMEOUT 300 LABELS system)
