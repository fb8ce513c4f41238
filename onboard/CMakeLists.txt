# The onboard modules, lower layers first (each module's CMakeLists.txt is required).
add_subdirectory(core)
add_subdirectory(msgs)
add_subdirectory(maps)
foreach(module can_bus proprio suspension planner odometry)
  add_subdirectory(${module})
endforeach()
