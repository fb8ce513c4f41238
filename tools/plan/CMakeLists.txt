add_executable(polibot-plan plan_main.cpp plan_stub.cpp)
target_link_libraries(polibot-plan PRIVATE polibot_maps)
