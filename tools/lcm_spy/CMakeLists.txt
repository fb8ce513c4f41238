# SpyCheck: drives the real lcm-spy and reads its channel table (used by tests/system lcm-spy test).
set(SPYCHECK_DIR ${CMAKE_BINARY_DIR}/spycheck)
add_custom_command(
  OUTPUT ${POLIBOT_JAVA_DIR}/polibot_spycheck.jar
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SPYCHECK_DIR}
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp /usr/share/java/lcm.jar -d ${SPYCHECK_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/SpyCheck.java
  COMMAND ${Java_JAR_EXECUTABLE} cf ${POLIBOT_JAVA_DIR}/polibot_spycheck.jar -C ${SPYCHECK_DIR} .
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/SpyCheck.java
  COMMENT "javac SpyCheck")
add_custom_target(polibot_spycheck ALL DEPENDS ${POLIBOT_JAVA_DIR}/polibot_spycheck.jar)
# Issue 16: SpyCheck validates the table cells it prints (channel names come from the network).
find_program(POLIBOT_JAVA java)
if(POLIBOT_JAVA)
  add_test(NAME test_lcm_spy_cells COMMAND ${POLIBOT_JAVA} -cp
    /usr/share/java/lcm.jar:${POLIBOT_JAVA_DIR}/polibot_spycheck.jar SpyCheck --self-test)
  set_tests_properties(test_lcm_spy_cells PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "self-test passed")
endif()
