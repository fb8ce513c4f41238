# polibot-suspension-model: validation (Tables 4.7-4.9), sweeps (Figs. 4.10-4.15), X-shaped
# comparison (Figs. 4.17-4.18), wall climb (Fig. 4.9), geometry reconstruction.
add_executable(polibot-suspension-model main.cpp reconstruct.cpp)
target_link_libraries(polibot-suspension-model PRIVATE polibot_suspension_model polibot_opencv yaml-cpp)
polibot_install_programs(polibot-suspension-model)
target_include_directories(polibot-suspension-model PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
