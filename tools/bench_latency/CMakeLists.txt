add_executable(polibot-latency-probe latency_probe.cpp)
target_link_libraries(polibot-latency-probe PRIVATE polibot_can_bus polibot_core polibot_msgs polibot_lcmtypes PkgConfig::LCM)
