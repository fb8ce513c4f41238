polibot_add_gtest(test_can_codec test_codec.cpp LIBS polibot_can_codec polibot_core)
polibot_add_gtest(test_can_dbc test_dbc_tables.cpp LIBS polibot_can_codec)
target_compile_definitions(test_can_dbc PRIVATE POLIBOT_DBC_FILE="${POLIBOT_DBC_FILE}"
  POLIBOT_PYTHON3="${PYTHON3}")
polibot_add_gtest(test_can_cantools_crosscheck test_cantools_crosscheck.cpp
  LIBS polibot_can_codec polibot_can_bus yaml-cpp TIMEOUT 120)
target_compile_definitions(test_can_cantools_crosscheck PRIVATE POLIBOT_DBC_FILE="${POLIBOT_DBC_FILE}"
  POLIBOT_PYTHON3="${PYTHON3}")
