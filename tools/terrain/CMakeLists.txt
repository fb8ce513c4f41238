# polibot-terrain: offline dataset / feature ranking and selection / training / evaluation.
add_library(polibot_terrain_lib STATIC src/terrain_dataset.cpp src/csv_loader.cpp
  src/terrain_learning.cpp)
target_include_directories(polibot_terrain_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(polibot_terrain_lib PUBLIC polibot_proprio_node polibot_liblinear
  polibot_lcmtypes PkgConfig::LCM)

add_executable(polibot-terrain src/terrain_main.cpp)
target_link_libraries(polibot-terrain PRIVATE polibot_terrain_lib polibot_opencv)
