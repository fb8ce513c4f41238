# tools/track_study: the segmented-track study builds a closed 56-shoe loop of the shared
# geometry's length, drives the locked half vehicle at the commanded speed, repeats bit for bit,
# and refuses bad options.
polibot_add_script_test(test_tools_track_study
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_track_study.sh TIMEOUT 120)
