polibot_add_gtest(test_proprio_lib
  test_signals.cpp test_windowed_moments.cpp test_model.cpp test_pipeline.cpp
  test_spectral_features.cpp test_terrain_filter.cpp
  LIBS polibot_proprio polibot_msgs_view polibot_core TIMEOUT 60)
polibot_add_gtest(test_proprio_node test_proprio_node.cpp
  LIBS polibot_proprio_node polibot_msgs_view polibot_node_runner polibot_can_codec
  TIMEOUT 60)
polibot_add_gtest(test_terrain_tool test_terrain_tool.cpp test_csv_loader.cpp
  LIBS polibot_terrain_lib polibot_msgs_view polibot_node_runner polibot_can_codec yaml-cpp
  TIMEOUT 120)
add_dependencies(test_terrain_tool polibot-terrain)
polibot_add_gtest(test_proprio_node_rejects test_proprio_node_rejects.cpp
  LIBS polibot_proprio_node polibot_can_codec TIMEOUT 30)
