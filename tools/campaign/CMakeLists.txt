# polibot-campaign (issue 18): many closed-loop runs, local or on Slurm, with one report.
#  polibot-closedloop: one deterministic in-process lockstep run (sim + onboard nodes)
#  polibot-campaign:   the Python orchestrator (tools/campaign/polibot_campaign.py), copied to bin/
add_executable(polibot-closedloop closedloop_main.cpp)
# polibot_replay (tools/replay) and polibot_sim are defined in later folders: linked by name.
target_link_libraries(polibot-closedloop PRIVATE polibot_replay polibot_sim polibot_can_bus
  polibot_lcmtypes polibot_core PkgConfig::LCM)
polibot_install_programs(polibot-closedloop)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/polibot_campaign.py
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/polibot-campaign COPYONLY FILE_PERMISSIONS
  OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
install(PROGRAMS ${CMAKE_CURRENT_SOURCE_DIR}/polibot_campaign.py DESTINATION ${CMAKE_INSTALL_BINDIR}
  RENAME polibot-campaign COMPONENT runtime)
