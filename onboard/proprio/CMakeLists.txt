# polibot_proprio: pure terrain-learning library (signals, streaming moments, model, classifier).
add_library(polibot_proprio STATIC
  src/signals.cpp src/windowed_moments.cpp src/spectral_features.cpp src/terrain_filter.cpp
  src/model.cpp src/classifier.cpp src/pipeline.cpp)
target_include_directories(polibot_proprio PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
# unsupported/Eigen/FFT (header-only) is used inside spectral_features.cpp only (the header hides
# it), so consumers of the exported library need no Eigen.
target_include_directories(polibot_proprio PRIVATE
  $<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>)

# polibot_proprio_node: the Node (CAN decode -> 100 Hz samples -> POLIBOT_TERRAIN/SENSORS).
add_library(polibot_proprio_node STATIC src/can_sampler.cpp src/proprio_node.cpp)
target_link_libraries(polibot_proprio_node PUBLIC polibot_proprio polibot_core polibot_can_codec
  polibot_lcmtypes yaml-cpp)
polibot_config(params/proprio.yaml)
polibot_share(DEST models FILES models/terrain_default.pbtm)

add_executable(polibot-proprio src/proprio_main.cpp)
target_link_libraries(polibot-proprio PRIVATE polibot_proprio_node polibot_node_runner)
polibot_install_programs(polibot-proprio)

add_executable(polibot-bench-proprio bench/bench_proprio.cpp)
target_link_libraries(polibot-bench-proprio PRIVATE polibot_proprio_node)
set_property(GLOBAL APPEND PROPERTY POLIBOT_BENCHMARKS polibot-bench-proprio)
