#pragma once
// Deterministic lockstep replay: recorded CAN frames (candump log) and LCM messages (LCM log) are
// merged on log time and fed to Node objects — the same classes the live processes run — which are
// stepped at their period boundaries on log time. Node outputs go to an LCM log (and CAN outputs
// to a candump log). Messages a replayed node publishes are routed to the other replayed nodes that
// subscribe to them; the recorded copies of those channels are dropped from the input, so the
// replay recomputes the whole chain instead of mixing old and new outputs.
//
// Ordering (what makes it deterministic): events are processed in (time, source, sequence) order;
// before an input event at time t, every node whose next step time <= t is stepped, nodes in the
// order given, step times in increasing order. No wall clock, no threads.
#include <memory>
#include <string>
#include <vector>

#include "lcm_log_reader.hpp"
#include "polibot/core/node.hpp"

namespace polibot::replay {

struct ReplayInputs {
  std::string candump_path;     // may be empty
  std::string lcm_log_path;     // may be empty
  double start_offset_s = 0.0;  // skip the first seconds of the logs
  double duration_s = 0.0;      // 0 = to the end
  // An input time more than this ahead of (or 0.1 s behind) that input's previous time is dropped
  // and counted; a consistent new time base (10 events) is a gap: the nodes are not stepped
  // through it, their schedules restart after it.
  double max_time_jump_s = 5.0;
};

struct ReplayStats {
  int64_t can_frames = 0;
  int64_t lcm_events_in = 0;
  int64_t lcm_events_dropped = 0;  // recorded copies of channels the replayed nodes produce
  int64_t steps = 0;
  int64_t messages_out = 0;
  int64_t can_frames_out = 0;
  int64_t first_time_us = 0;
  int64_t last_time_us = 0;
  int64_t time_jumps_rejected = 0;      // input events dropped by the time check
  int64_t time_gaps_skipped = 0;        // gaps the nodes were not stepped through
  int64_t skipped_time_us = 0;          // their total length
  int64_t candump_malformed_lines = 0;  // lines of the candump log that are not a frame
  LcmLogDamage lcm_damage;              // what the LCM log reader had to skip
  int64_t undeclared_messages = 0;      // published on a channel the node does not declare
  std::string undeclared_example;       // "<node> on <channel>", the first of them
  bool input_damaged() const { return candump_malformed_lines > 0 || lcm_damage.any(); }
};

// Runs the replay. Throws std::runtime_error for unreadable inputs (before any output is written):
// a missing file, an LCM log that is empty or not an LCM log. Damage inside the logs (bad lines,
// truncated or corrupted LCM events) is skipped and reported in the stats.
ReplayStats run_replay(const ReplayInputs& inputs, std::vector<core::Node*> nodes,
                       const std::string& out_lcm_log, const std::string& out_candump);

}  // namespace polibot::replay
