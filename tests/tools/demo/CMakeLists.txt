# polibot-demo-monitor's input checks (issue 16: validate at the edge, count rejects).
polibot_add_gtest(test_demo_monitor test_demo_monitor.cpp
  LIBS polibot_demo_monitor polibot_msgs_view TIMEOUT 60)
