# polibot_can_codec: the CAN protocol codec (heap-free, firmware flags). polibot.dbc is the source
# of truth; tests/firmware/can checks the codec tables against it with cantools.
add_library(polibot_can_codec STATIC src/polibot_codec.cpp)
target_include_directories(polibot_can_codec PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
polibot_firmware_flags(polibot_can_codec)
set(POLIBOT_DBC_FILE ${CMAKE_CURRENT_SOURCE_DIR}/polibot.dbc CACHE INTERNAL "Polibot CAN DBC")
