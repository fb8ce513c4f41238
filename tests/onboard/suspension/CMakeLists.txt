polibot_add_gtest(test_suspension_geometry test_geometry.cpp LIBS polibot_geometry)
polibot_add_gtest(test_suspension_model test_model.cpp LIBS polibot_suspension_model yaml-cpp)
polibot_add_gtest(test_suspension_sinkage test_sinkage.cpp LIBS polibot_sinkage yaml-cpp)
# Every node builds its sinkage table (~120 model solves) at init: ~1 s in total here, ~100 s in
# the Debug sanitizer build (make test-asan), hence the timeout.
polibot_add_gtest(test_suspension_node test_node.cpp patch_encoder.cpp
  LIBS polibot_suspension_node polibot_msgs polibot_node_runner yaml-cpp TIMEOUT 400)
# Validate / sweep / compare-x / wall of polibot-suspension-model, checked against thesis trends.
polibot_add_script_test(test_suspension_model_tool
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_tool_checks.sh TIMEOUT 120)
