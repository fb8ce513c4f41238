# Generates the C++ headers and the Java jar of the message set with lcm-gen.
file(GLOB POLIBOT_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
find_program(LCM_GEN lcm-gen REQUIRED)
set(LCM_CPP_DIR ${CMAKE_BINARY_DIR}/lcmtypes/cpp)
set(LCM_JAVA_DIR ${CMAKE_BINARY_DIR}/lcmtypes/java)
set(headers)
foreach(f ${POLIBOT_LCM_FILES})
  get_filename_component(n ${f} NAME_WE)
  list(APPEND headers ${LCM_CPP_DIR}/polibot/${n}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LCM_CPP_DIR}
  COMMAND ${LCM_GEN} -x --cpp-hpath ${LCM_CPP_DIR} ${POLIBOT_LCM_FILES}
  DEPENDS ${POLIBOT_LCM_FILES}
  COMMENT "lcm-gen C++")
add_custom_target(polibot_lcmtypes_cpp DEPENDS ${headers})
add_library(polibot_lcmtypes INTERFACE)
add_dependencies(polibot_lcmtypes polibot_lcmtypes_cpp)
target_include_directories(polibot_lcmtypes SYSTEM INTERFACE ${LCM_CPP_DIR})
target_link_libraries(polibot_lcmtypes INTERFACE PkgConfig::LCM)
# lcm 1.3.1's generated code decodes double arrays through an int64_t* (lcm_coretypes.h
# __double_decode_array): a strict-aliasing violation. Seen here at -O2: a value-initialised
# sim_ground_truth_t decoded from a log kept all its doubles at 0. Every user of the types gets
# -fno-strict-aliasing.
target_compile_options(polibot_lcmtypes INTERFACE -fno-strict-aliasing)

set(JAR ${POLIBOT_JAVA_DIR}/polibot_lcmtypes.jar)
add_custom_command(
  OUTPUT ${JAR}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${LCM_JAVA_DIR}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LCM_JAVA_DIR}/src ${LCM_JAVA_DIR}/classes
  COMMAND ${LCM_GEN} -j --jpath ${LCM_JAVA_DIR}/src ${POLIBOT_LCM_FILES}
  COMMAND sh -c "${Java_JAVAC_EXECUTABLE} -nowarn -cp /usr/share/java/lcm.jar -d ${LCM_JAVA_DIR}/classes ${LCM_JAVA_DIR}/src/polibot/*.java"
  COMMAND ${Java_JAR_EXECUTABLE} cf ${JAR} -C ${LCM_JAVA_DIR}/classes .
  DEPENDS ${POLIBOT_LCM_FILES}
  COMMENT "lcm-gen Java + javac -> polibot_lcmtypes.jar")
add_custom_target(polibot_lcmtypes_jar ALL DEPENDS ${JAR})
