polibot_add_gtest(test_planner_laplace test_laplace.cpp LIBS polibot_planner polibot_core TIMEOUT 120)
polibot_add_gtest(test_planner_hapf test_hapf.cpp test_terrain_kinematics.cpp LIBS polibot_planner polibot_core TIMEOUT 120)
polibot_add_gtest(test_planner_node test_planner_node.cpp
  LIBS polibot_planner_node polibot_msgs_view polibot_node_runner polibot_can_codec TIMEOUT 180)
polibot_add_gtest(test_planner_local test_local_planner.cpp LIBS polibot_planner polibot_core TIMEOUT 60)
polibot_add_gtest(test_planner_sinkage test_sinkage_model.cpp LIBS polibot_planner TIMEOUT 60)
polibot_add_gtest(test_planner_hard_maps test_hard_maps.cpp LIBS polibot_planner TIMEOUT 120)
polibot_add_gtest(test_planner_solvers test_planner_solvers.cpp LIBS polibot_planner TIMEOUT 120)
# TIMEOUT is a hang guard: 1.4 s in RelWithDebInfo, 119 s in make test-asan (Debug + ASan).
polibot_add_gtest(test_planner_node_hostile test_planner_node_hostile.cpp
  LIBS polibot_planner_node polibot_msgs_view polibot_node_runner polibot_can_codec TIMEOUT 600)
polibot_add_gtest(test_planner_shortening test_path_shortening.cpp LIBS polibot_planner polibot_core TIMEOUT 120)
# The same closed loop with full patches and with keyframes + deltas: byte-identical outputs.
polibot_add_gtest(test_planner_node_patch_delta test_planner_node_patch_delta.cpp
  LIBS polibot_planner_node polibot_msgs polibot_node_runner polibot_can_codec TIMEOUT 300)
