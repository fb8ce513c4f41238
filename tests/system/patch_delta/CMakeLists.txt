# Issue 17 item 6: terrain patch keyframes + deltas give byte-identical closed-loop outputs.
polibot_add_script_test(test_system_patch_delta
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_patch_delta.sh TIMEOUT 400 LABELS system)
