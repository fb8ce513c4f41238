# Suspension module (thesis 3.2.2, 3.3.4, 4.2.1-4.2.3, App. A-D).
#  polibot_geometry          geometry file loader + kinematics (shared with the simulator)
#  polibot_suspension_model  quasi-static inverse kinematic model (21 x 21), X-shaped model
#  polibot_sinkage           sinkage service for the planner (cost c4)
#  polibot_suspension_node   the Node of the onboard process; polibot-suspension the process
polibot_config(params/suspension.yaml params/polibot_geometry.yaml)

add_library(polibot_geometry src/geometry.cpp)
target_include_directories(polibot_geometry PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(polibot_geometry PUBLIC polibot_core)

add_library(polibot_suspension_model src/model.cpp src/validation.cpp src/xshaped.cpp)
target_link_libraries(polibot_suspension_model PUBLIC polibot_geometry Eigen3::Eigen)
add_library(polibot_sinkage src/sinkage.cpp)
target_link_libraries(polibot_sinkage PUBLIC polibot_geometry PRIVATE polibot_suspension_model)
add_library(polibot_suspension_node src/suspension_node.cpp)
target_link_libraries(polibot_suspension_node PUBLIC polibot_suspension_model polibot_sinkage
  polibot_core polibot_msgs polibot_lcmtypes)
add_executable(polibot-suspension src/suspension_main.cpp)
target_link_libraries(polibot-suspension PRIVATE polibot_suspension_node polibot_node_runner)
polibot_install_programs(polibot-suspension)
add_executable(polibot-bench-suspension src/bench_suspension.cpp)
target_link_libraries(polibot-bench-suspension PRIVATE polibot_suspension_node)
set_property(GLOBAL APPEND PROPERTY POLIBOT_BENCHMARKS polibot-bench-suspension)
