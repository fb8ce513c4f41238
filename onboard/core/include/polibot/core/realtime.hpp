#pragma once
// Real-time setup for a process: lock memory (mlockall) and optionally SCHED_FIFO. Failing to get
// either (no privilege, container) is a warning on stderr, never a failure: returns what worked.
#include <string>

namespace polibot::core {

struct RealtimeResult {
  bool memory_locked = false;
  bool fifo_scheduling = false;
  std::string warnings;  // empty when everything requested worked
};

RealtimeResult setup_realtime(bool lock_memory, int fifo_priority /* 0 = no SCHED_FIFO */);

// Process resource usage: CPU seconds (user+system) and peak RSS in KiB.
double process_cpu_seconds();
long process_max_rss_kb();

}  // namespace polibot::core
