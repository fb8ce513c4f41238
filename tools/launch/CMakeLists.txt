add_executable(polibot-launch launch_main.cpp)
target_link_libraries(polibot-launch PRIVATE polibot_core)
polibot_install_programs(polibot-launch)
