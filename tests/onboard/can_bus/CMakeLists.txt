polibot_add_gtest(test_can_candump test_candump.cpp LIBS polibot_can_bus polibot_core)
polibot_add_gtest(test_can_udpbus test_udpbus.cpp LIBS polibot_can_bus polibot_core NETNS)
# The same send/receive tests in the host's own network namespace, where `make demo` runs: there
# the loopback interface may refuse multicast and the bus falls back to the kernel's route (a
# send-only transport that left by another interface reached no one: the planner's drive commands
# never arrived in make demo, while every namespaced test passed). TTL 0: nothing leaves the host.
add_test(NAME test_can_udpbus_host_namespace COMMAND test_can_udpbus
  --gtest_filter=UdpBus.SendOnly*:UdpBus.TwoTransports*:UdpBus.ThreeTransports*)
set_tests_properties(test_can_udpbus_host_namespace PROPERTIES TIMEOUT 60)
polibot_add_gtest(test_can_socketcan test_socketcan.cpp LIBS polibot_can_bus)
polibot_add_gtest(test_can_transport_urls test_transport_urls.cpp LIBS polibot_can_bus)
polibot_add_script_test(test_candecode_cli TIMEOUT 60
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_candecode_cli.sh $<TARGET_FILE:polibot-candecode>)
polibot_add_script_test(test_can_udpbus_processes NETNS TIMEOUT 60
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_udpbus_processes.sh $<TARGET_FILE:polibot-canplay>
  $<TARGET_FILE:polibot-candecode>)
