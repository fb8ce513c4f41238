# polibot_msgs: the message contract on top of the lcm-gen types (lcmtypes/): channel names
# (channels.hpp), and the terrain patch encoder / decoder / view (terrain_patch.hpp). No I/O.
# polibot_msgs_view: the LCM-free part (channel names, constants, TerrainPatchView) for the pure
# algorithm libraries.
add_library(polibot_msgs_view INTERFACE)
target_include_directories(polibot_msgs_view INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)

add_library(polibot_msgs STATIC src/terrain_patch.cpp)
target_link_libraries(polibot_msgs PUBLIC polibot_msgs_view polibot_lcmtypes)
