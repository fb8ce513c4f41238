# The message contract library (onboard/msgs): terrain patch deltas (encoder, decoder, rejects).
polibot_add_gtest(test_msgs_terrain_patch_delta test_terrain_patch_delta.cpp
  LIBS polibot_msgs polibot_core TIMEOUT 60)
