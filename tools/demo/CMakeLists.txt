if(TARGET polibot_maps)
  add_executable(polibot-demo-monitor demo_monitor.cpp)
  target_link_libraries(polibot-demo-monitor PRIVATE polibot_lcmtypes polibot_maps polibot_planner polibot_can_bus polibot_opencv PkgConfig::LCM)
endif()
