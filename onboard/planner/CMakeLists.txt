# polibot_planner: pure planning algorithms (no LCM, no CAN).
add_library(polibot_planner STATIC
  src/laplace.cpp src/planning_grid.cpp src/hapf.cpp src/sinkage_model.cpp src/kinematics.cpp
  src/grid_search.cpp src/local_planner.cpp src/traversability.cpp
  src/path_shortening.cpp src/backbone.cpp)
target_include_directories(polibot_planner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(polibot_planner PUBLIC polibot_maps polibot_msgs_view polibot_core Eigen3::Eigen PRIVATE yaml-cpp polibot_opencv)
# The solver and the local cycle are tight loops over contiguous arrays: -O3 lets GCC vectorize them
# (about 20 % faster than the default -O2 of RelWithDebInfo). Not for sanitizer builds.
if(NOT POLIBOT_SANITIZE AND NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  set_source_files_properties(src/laplace.cpp src/local_planner.cpp PROPERTIES COMPILE_OPTIONS "-O3")
endif()
# c4 comes from the suspension module's sinkage service (wheel loads of the quasi-static model).
target_link_libraries(polibot_planner PRIVATE polibot_sinkage)

# The onboard process: node library (tests drive it directly) and the executable.
add_library(polibot_planner_node STATIC src/planner_node.cpp)
target_link_libraries(polibot_planner_node PUBLIC polibot_planner polibot_core polibot_msgs polibot_lcmtypes
  polibot_can_codec)
add_executable(polibot-planner src/planner_main.cpp)
target_link_libraries(polibot-planner PRIVATE polibot_planner_node polibot_node_runner)
polibot_install_programs(polibot-planner)
polibot_config(params/planner.yaml)
