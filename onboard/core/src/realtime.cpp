#include "polibot/core/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstring>

namespace polibot::core {

RealtimeResult setup_realtime(bool lock_memory, int fifo_priority) {
  RealtimeResult r;
  if (lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
    } else {
      r.warnings += std::string("mlockall failed (") + std::strerror(errno) +
                    "): memory may be paged; run as root or raise RLIMIT_MEMLOCK. ";
    }
  }
  if (fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = fifo_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
      r.fifo_scheduling = true;
    } else {
      r.warnings += std::string("SCHED_FIFO not permitted (") + std::strerror(errno) +
                    "): running with the default scheduler. ";
    }
  }
  return r;
}

double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

long process_max_rss_kb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace polibot::core
