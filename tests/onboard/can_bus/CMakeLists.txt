polibot_add_gtest(test_can_candump test_candump.cpp LIBS polibot_can_bus polibot_core)
polibot_add_gtest(test_can_udpbus test_udpbus.cpp LIBS polibot_can_bus polibot_core NETNS)
polibot_add_gtest(test_can_socketcan test_socketcan.cpp LIBS polibot_can_bus)
polibot_add_gtest(test_can_transport_urls test_transport_urls.cpp LIBS polibot_can_bus)
polibot_add_script_test(test_candecode_cli TIMEOUT 60
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_candecode_cli.sh $<TARGET_FILE:polibot-candecode>)
polibot_add_script_test(test_can_udpbus_processes NETNS TIMEOUT 60
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_udpbus_processes.sh $<TARGET_FILE:polibot-canplay>
  $<TARGET_FILE:polibot-candecode>)
