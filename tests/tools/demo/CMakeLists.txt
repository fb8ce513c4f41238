# polibot-demo-monitor's input checks (issue 16: validate at the edge, count rejects).
if(TARGET polibot_demo_monitor)
  polibot_add_gtest(test_demo_monitor test_demo_monitor.cpp LIBS polibot_demo_monitor TIMEOUT 60)
endif()
