# libFuzzer targets for every parser and decoder (issue 16). Built only in a clang build configured
# with -DPOLIBOT_FUZZ=ON (tools/fuzz/run_fuzz.sh does that in build-fuzz/); in the normal (gcc)
# build this folder registers the bounded smoke test that runs them from `make test`.
#   seeds:        tests/fuzz/corpus/<target>/      (checked in)
#   regressions:  tests/fuzz/regressions/<target>/ (every crash ever found, run first, must pass)
set(POLIBOT_FUZZ_TARGETS fuzz_can_codec fuzz_candump fuzz_udpbus fuzz_lcm_messages fuzz_lcm_log
  fuzz_movingai fuzz_dtm fuzz_params fuzz_terrain_model fuzz_nodes fuzz_demo_monitor
  fuzz_terrain_patch_delta)
if(POLIBOT_FUZZ)
  function(polibot_add_fuzzer name)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE ${ARGN})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(${name} PRIVATE POLIBOT_SOURCE_DIR="${POLIBOT_SOURCE_DIR}"
      POLIBOT_DATA_DIR="${POLIBOT_SOURCE_DIR}/data")
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  endfunction()
  polibot_add_fuzzer(fuzz_can_codec polibot_can_codec)
  polibot_add_fuzzer(fuzz_candump polibot_can_bus)
  polibot_add_fuzzer(fuzz_udpbus polibot_can_bus)
  polibot_add_fuzzer(fuzz_lcm_messages polibot_msgs polibot_core polibot_lcmtypes)
  polibot_add_fuzzer(fuzz_lcm_log polibot_replay)
  polibot_add_fuzzer(fuzz_movingai polibot_maps)
  polibot_add_fuzzer(fuzz_dtm polibot_maps GDAL::GDAL)
  polibot_add_fuzzer(fuzz_params polibot_planner_node polibot_proprio_node polibot_suspension_node)
  polibot_add_fuzzer(fuzz_terrain_model polibot_proprio)
  polibot_add_fuzzer(fuzz_nodes polibot_planner_node polibot_proprio_node polibot_suspension_node
    polibot_msgs_view)
  polibot_add_fuzzer(fuzz_demo_monitor polibot_demo_monitor)
  polibot_add_fuzzer(fuzz_terrain_patch_delta polibot_msgs polibot_lcmtypes)
  add_custom_target(polibot_fuzzers DEPENDS ${POLIBOT_FUZZ_TARGETS})
else()
  # `make test`: builds the fuzzers in <build>-fuzz with clang and runs each for a few seconds on
  # its seeds + regressions, with -rss_limit_mb. SKIP (exit 0 with a message) without clang.
  polibot_add_script_test(test_fuzz_smoke
    COMMAND ${CMAKE_SOURCE_DIR}/tools/fuzz/run_fuzz.sh smoke TIMEOUT 1500 LABELS fuzz no_asan)
endif()
