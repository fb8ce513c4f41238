# The map library (onboard/maps): DTM and MovingAI I/O, terrain analysis, synthetic Mars terrain.
polibot_add_gtest(test_maps test_dtm.cpp test_movingai.cpp test_mars_terrain.cpp
  LIBS polibot_maps GDAL::GDAL TIMEOUT 120)
polibot_add_gtest(test_maps_limits test_map_limits.cpp LIBS polibot_maps GDAL::GDAL TIMEOUT 60)
polibot_add_gtest(test_maps_clearance test_clearance_transform.cpp LIBS polibot_maps polibot_core
  TIMEOUT 60)
