# polibot_can_bus: CAN transports (SocketCAN, user-space UDP bus, candump logs) + polibot-candecode.
add_library(polibot_can_bus STATIC src/can_transport.cpp src/socketcan_transport.cpp
  src/udpbus_transport.cpp src/candump.cpp)
target_include_directories(polibot_can_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(polibot_can_bus PUBLIC polibot_can_codec)

add_executable(polibot-candecode tools/candecode.cpp)
target_link_libraries(polibot-candecode PRIVATE polibot_can_bus)

add_executable(polibot-canplay tools/canplay.cpp)
target_link_libraries(polibot-canplay PRIVATE polibot_can_bus)
