# polibot_maps: DTM / MovingAI I/O, terrain analysis, synthetic Mars terrain (used by the sim too).
add_library(polibot_maps STATIC
  src/dtm.cpp src/movingai.cpp src/terrain_analysis.cpp src/mars_terrain.cpp)
target_include_directories(polibot_maps PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(polibot_maps PUBLIC GDAL::GDAL PRIVATE polibot_opencv)

# polibot_planner: pure planning algorithms (no LCM, no CAN).
add_library(polibot_planner STATIC
  src/laplace.cpp src/planning_grid.cpp src/hapf.cpp src/sinkage_model.cpp src/kinematics.cpp
  src/grid_search.cpp src/local_planner.cpp)
target_include_directories(polibot_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(polibot_planner PUBLIC polibot_maps Eigen3::Eigen PRIVATE yaml-cpp polibot_opencv)
# The solver and the local cycle are tight loops over contiguous arrays: -O3 lets GCC vectorize them
# (about 20 % faster than the default -O2 of RelWithDebInfo). Not for sanitizer builds.
if(NOT POLIBOT_SANITIZE AND NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  set_source_files_properties(src/laplace.cpp src/local_planner.cpp PROPERTIES COMPILE_OPTIONS "-O3")
endif()
# c4 from the suspension engineer's sinkage service when it is built and its API matches.
if(TARGET polibot_sinkage AND EXISTS ${CMAKE_SOURCE_DIR}/onboard/suspension/include/polibot/suspension/sinkage.hpp)
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_INCLUDES ${CMAKE_SOURCE_DIR}/onboard/suspension/include ${CMAKE_SOURCE_DIR}/onboard/core/include
    ${CMAKE_SOURCE_DIR}/firmware/can/include /usr/include/yaml-cpp)
  # Compile-only check of the API (the library itself may not be built yet at configure time).
  set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
  set(CMAKE_REQUIRED_FLAGS "-std=c++17")
  check_cxx_source_compiles("
    #include \"polibot/suspension/sinkage.hpp\"
    int main() {
      polibot::suspension::SinkageService s(
          polibot::suspension::load_geometry(polibot::suspension::default_geometry_path()));
      double z = s.sinkage_m(0.0, 0.0, polibot::suspension::bekker_for_material(2)); return z > 0; }"
    POLIBOT_PLANNER_SINKAGE_API_OK)
  unset(CMAKE_REQUIRED_INCLUDES)
  unset(CMAKE_TRY_COMPILE_TARGET_TYPE)
  unset(CMAKE_REQUIRED_FLAGS)
  if(POLIBOT_PLANNER_SINKAGE_API_OK)
    target_link_libraries(polibot_planner PRIVATE polibot_sinkage)
    target_compile_definitions(polibot_planner PRIVATE POLIBOT_HAVE_SINKAGE=1)
  else()
    message(STATUS "planner: polibot_sinkage API differs from the expected one; using the built-in Bekker model")
  endif()
endif()

# The onboard process: node library (tests drive it directly) and the executable.
add_library(polibot_planner_node STATIC src/planner_node.cpp)
target_include_directories(polibot_planner_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(polibot_planner_node PUBLIC polibot_planner polibot_core polibot_msgs polibot_lcmtypes
  polibot_can_codec)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/planner_main.cpp AND TARGET polibot_node_runner)
  add_executable(polibot-planner src/planner_main.cpp)
  target_link_libraries(polibot-planner PRIVATE polibot_planner_node polibot_node_runner)
  target_compile_definitions(polibot-planner PRIVATE
    POLIBOT_PLANNER_PARAMS="${CMAKE_CURRENT_SOURCE_DIR}/params/planner.yaml")
endif()
