# polibot-campaign: expansion, parameters, Wilson interval (fast); short real runs: determinism,
# failure recording, resume, report (a few 10 s lockstep runs).
polibot_add_script_test(test_tools_campaign_unit
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign_unit.py TIMEOUT 60)
polibot_add_script_test(test_tools_campaign_runs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign_runs.py TIMEOUT 240)
polibot_add_script_test(test_tools_closedloop_site_params
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_closedloop_site.sh TIMEOUT 60)
polibot_add_script_test(test_tools_closedloop_odometry_start
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_closedloop_odometry_start.sh TIMEOUT 60)
