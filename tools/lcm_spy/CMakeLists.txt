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
