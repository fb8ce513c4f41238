# polibot-demo-monitor's input checks (issue 16: validate at the edge, count rejects).
polibot_add_gtest(test_demo_monitor test_demo_monitor.cpp
  LIBS polibot_demo_monitor polibot_msgs_view TIMEOUT 60)
# The demo's compressed LCM log writer: a clean stop leaves a whole frame with every message.
polibot_add_script_test(test_tools_zstd_logger COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_zstd_logger.sh
  NETNS TIMEOUT 60 LABELS "system")
# make_stack.sh and a scenario's site (planner_params, dtm files, the terrain_feedback=off overlay).
polibot_add_script_test(test_tools_demo_make_stack
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_make_stack.sh TIMEOUT 60)
