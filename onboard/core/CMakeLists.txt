# Real-time core: containers, clocks, timing, allocation counting, parameters, node runner.
add_library(polibot_core
  src/alloc_counter.cpp src/clock.cpp src/params.cpp src/realtime.cpp src/resources.cpp src/world.cpp
  src/timing_stats.cpp)
target_include_directories(polibot_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(polibot_core PUBLIC polibot_can_codec polibot_msgs_view yaml-cpp)

# The LCM side of the core: live node runner and LCM-log sinks (used by processes and replay).
add_library(polibot_node_runner src/node_runner.cpp src/lcm_sinks.cpp src/output_queue.cpp)
target_include_directories(polibot_node_runner PUBLIC include)
target_link_libraries(polibot_node_runner PUBLIC polibot_core polibot_lcmtypes PkgConfig::LCM Threads::Threads)
# polibot_can_bus is defined later (onboard/can_bus); target names resolve at generate time.
target_link_libraries(polibot_node_runner PUBLIC polibot_can_bus)
