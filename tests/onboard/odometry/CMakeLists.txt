polibot_add_gtest(test_odometry_lib test_kinematics.cpp LIBS polibot_odometry TIMEOUT 30)
polibot_add_gtest(test_odometry_filter test_filter.cpp
  LIBS polibot_odometry_node polibot_msgs_view polibot_node_runner polibot_can_codec TIMEOUT 120)
polibot_add_script_test(test_odometry_turn_stuck TIMEOUT 120
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_turn_stuck.sh)
polibot_add_script_test(test_odometry_replay TIMEOUT 120
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_odometry_replay.sh)
