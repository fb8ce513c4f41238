# Small helpers shared by every module.

# polibot_add_gtest(NAME src... LIBS lib... [NETNS] [LABELS l...] [TIMEOUT s])
# (TIMEOUT s is multiplied by POLIBOT_TEST_TIMEOUT_FACTOR: 10 in the sanitizer build, else 1.)
# NETNS runs the test inside a private network namespace (unshare -n) with a loopback multicast
# route, so LCM traffic never leaves the machine (see tools/netns_run.sh).
function(polibot_add_gtest name)
  cmake_parse_arguments(T "NETNS" "TIMEOUT" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main Threads::Threads)
  target_compile_definitions(${name} PRIVATE
    POLIBOT_SOURCE_DIR="${POLIBOT_SOURCE_DIR}" POLIBOT_DATA_DIR="${POLIBOT_SOURCE_DIR}/data"
    POLIBOT_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  math(EXPR T_TIMEOUT "${T_TIMEOUT} * ${POLIBOT_TEST_TIMEOUT_FACTOR}")
  if(T_NETNS)
    add_test(NAME ${name} COMMAND ${CMAKE_SOURCE_DIR}/tools/netns_run.sh $<TARGET_FILE:${name}>)
  else()
    add_test(NAME ${name} COMMAND ${name})
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
endfunction()

# polibot_add_script_test(NAME COMMAND... [NETNS] [TIMEOUT s]) for tests written as scripts.
function(polibot_add_script_test name)
  cmake_parse_arguments(T "NETNS" "TIMEOUT" "COMMAND;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  math(EXPR T_TIMEOUT "${T_TIMEOUT} * ${POLIBOT_TEST_TIMEOUT_FACTOR}")
  if(T_NETNS)
    add_test(NAME ${name} COMMAND ${CMAKE_SOURCE_DIR}/tools/netns_run.sh ${T_COMMAND})
  else()
    add_test(NAME ${name} COMMAND ${T_COMMAND})
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}"
    ENVIRONMENT "POLIBOT_BUILD_DIR=${CMAKE_BINARY_DIR};POLIBOT_SOURCE_DIR=${CMAKE_SOURCE_DIR};POLIBOT_DATA_DIR=${CMAKE_SOURCE_DIR}/data")
endfunction()

# Firmware code builds as it would for the microcontroller: no exceptions, no RTTI.
function(polibot_firmware_flags target)
  target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
endfunction()
