foreach(module can motor_controller sensor_node)
  add_subdirectory(${module})
endforeach()
