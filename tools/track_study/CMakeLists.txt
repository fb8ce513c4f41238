# polibot-track-study: the locked rover on a segmented (56-shoe) track, an issue-15 study
# (README.md). Built with the tree so its test runs; not installed (a study, not a product tool).
add_executable(polibot-track-study track_study.cpp)
target_link_libraries(polibot-track-study PRIVATE polibot_sim_model PkgConfig::BULLET)
