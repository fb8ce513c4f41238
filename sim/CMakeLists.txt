# Polibot simulator (issue 3).
#  polibot_sim_model: Bullet vehicle model + terrain + geometry adapter (pure physics, no I/O)
#  polibot_sim:       simulation loop with firmware in the loop, sensors, CAN frames, LCM messages
#  polibot-sim:       the process (run a scenario realtime/lockstep, validate)
#  polibot-bench-sim: lockstep real-time-factor benchmark
add_library(polibot_sim_model STATIC src/vehicle_geometry.cpp src/terrain.cpp src/vehicle.cpp)
target_include_directories(polibot_sim_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(polibot_sim_model PUBLIC polibot_core PkgConfig::BULLET PRIVATE polibot_maps polibot_geometry)

add_library(polibot_sim STATIC src/simulation.cpp src/scenario.cpp src/validation.cpp)
target_include_directories(polibot_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(polibot_sim PUBLIC polibot_sim_model polibot_fw_motor_controller
  polibot_fw_sensor_node polibot_can_codec polibot_core polibot_msgs polibot_lcmtypes
  PRIVATE polibot_opencv)

add_executable(polibot-sim src/main.cpp)
target_link_libraries(polibot-sim PRIVATE polibot_sim polibot_can_bus polibot_node_runner PkgConfig::LCM)
polibot_install_programs(polibot-sim)

add_executable(polibot-bench-sim src/bench.cpp)
target_link_libraries(polibot-bench-sim PRIVATE polibot_sim polibot_can_bus)
set_property(GLOBAL APPEND PROPERTY POLIBOT_BENCHMARKS polibot-bench-sim)

add_executable(polibot-sim-probe EXCLUDE_FROM_ALL src/probe.cpp)
target_link_libraries(polibot-sim-probe PRIVATE polibot_sim)
target_compile_definitions(polibot-sim-probe PRIVATE POLIBOT_SOURCE_DIR="${POLIBOT_SOURCE_DIR}")

polibot_config(params/polibot_sim.yaml params/polibot_sim_taut_belt.yaml)
file(GLOB _scenarios CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.yaml)
polibot_share(DEST scenarios FILES ${_scenarios})
# Sites shipped beside their scenarios (a scenario's relative dtm_file / material_file is relative
# to the scenario file): climb_hidden_sand's DTM and prior material map, made by
# scenarios/maps/make_climb_site.py.
file(GLOB _site_maps CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/maps/*.tif)
polibot_share(DEST scenarios/maps FILES ${_site_maps})
