# polibot_odometry: pure estimation library (kinematics, slip EKF, aligner, hazard monitor).
add_library(polibot_odometry STATIC src/kinematics.cpp src/slip_ekf.cpp src/monitors.cpp)
target_include_directories(polibot_odometry PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(polibot_odometry PUBLIC Eigen3::Eigen)

# polibot_odometry_node: the Node (CAN decode + fixes -> filter -> POLIBOT_POSE/ODOMETRY).
add_library(polibot_odometry_node STATIC src/odometry_node.cpp)
target_link_libraries(polibot_odometry_node PUBLIC polibot_odometry polibot_core polibot_can_codec
  polibot_lcmtypes yaml-cpp)
polibot_config(params/odometry.yaml)

add_executable(polibot-odometry src/odometry_main.cpp)
target_link_libraries(polibot-odometry PRIVATE polibot_odometry_node polibot_node_runner)
polibot_install_programs(polibot-odometry)

# polibot-odometry-eval: the node offline on a recorded run, scored against the simulator's truth.
add_executable(polibot-odometry-eval tools/odometry_eval.cpp)
target_link_libraries(polibot-odometry-eval PRIVATE polibot_odometry_node polibot_can_bus)
polibot_install_programs(polibot-odometry-eval)
