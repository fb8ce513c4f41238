# Fault injection on the demo stack (issue 16).
add_executable(polibot-fault-injector fault_injector.cpp)
target_link_libraries(polibot-fault-injector PRIVATE polibot_lcmtypes polibot_msgs
  polibot_can_bus polibot_can_codec PkgConfig::LCM)
set_target_properties(polibot-fault-injector PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
polibot_add_script_test(test_system_faults COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_faults.sh
  NETNS TIMEOUT 300 LABELS "system;no_asan")
