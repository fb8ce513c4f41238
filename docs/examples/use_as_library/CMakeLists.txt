# A user's project that plans with the installed Polibot libraries (find_package(polibot)).
cmake_minimum_required(VERSION 3.22)
project(polibot_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(polibot 0.1 REQUIRED)
add_executable(plan_mars plan_mars.cpp)
target_link_libraries(plan_mars PRIVATE polibot::polibot_planner polibot::polibot_core)
