# polibot_maps: pure map library (no LCM, no CAN, no planner): DTM and MovingAI I/O, terrain
# analysis (slope, obstacles, components, clearance), the seeded synthetic Mars generator and the
# hard benchmark maps. The planner, the simulator and the tools depend on it.
add_library(polibot_maps STATIC
  src/dtm.cpp src/movingai.cpp src/terrain_analysis.cpp src/mars_terrain.cpp src/hard_maps.cpp)
target_include_directories(polibot_maps PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(polibot_maps PUBLIC GDAL::GDAL PRIVATE polibot_opencv)
