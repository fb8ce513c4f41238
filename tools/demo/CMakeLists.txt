# The monitor's state, input checks and report (tested by tests/tools/demo).
add_library(polibot_demo_monitor STATIC monitor.cpp monitor_input.cpp monitor_report.cpp
  monitor_feedback.cpp)
target_include_directories(polibot_demo_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(polibot_demo_monitor PUBLIC polibot_lcmtypes polibot_maps polibot_planner
  polibot_can_bus polibot_core polibot_opencv PkgConfig::LCM)
add_executable(polibot-demo-monitor demo_monitor.cpp)
target_link_libraries(polibot-demo-monitor PRIVATE polibot_demo_monitor)
