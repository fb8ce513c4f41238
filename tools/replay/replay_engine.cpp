#include "replay_engine.hpp"

#include <algorithm>
#include <deque>
#include <lcm/lcm-cpp.hpp>
#include <set>
#include <stdexcept>

#include "lcm_log_reader.hpp"
#include "polibot/can_bus/can_transport.hpp"
#include "polibot/core/clock.hpp"
#include "polibot/core/lcm_sinks.hpp"

namespace polibot::replay {
namespace {

// Collects a node's outputs: writes them to the output log and queues them for the other nodes.
class RoutingSink final : public core::MessageSink {
 public:
  RoutingSink(core::LcmLogSink& log, std::vector<core::Node*>& nodes,
              std::vector<std::set<std::string>>& subscriptions, std::set<std::string> declared,
              ReplayStats& st)
      : log_(log),
        nodes_(nodes),
        subscriptions_(subscriptions),
        declared_(std::move(declared)),
        st_(st) {}
  void publish_raw(const char* channel, const uint8_t* data, int size, int64_t utime) override {
    log_.publish_raw(channel, data, size, utime);
    ++st_.messages_out;
    if (!declared_.count(channel)) {
      ++st_.undeclared_messages;  // the node's published_channels() is wrong: a bug to report
      if (st_.undeclared_example.empty())
        st_.undeclared_example = std::string(nodes_[self_]->name()) + " on " + channel;
    }
    // Deliver immediately, in node order: deterministic, and the same as a live stack on one host
    // where the message arrives before the next step of the subscriber.
    for (size_t i = 0; i < nodes_.size(); ++i)
      if (i != self_ && subscriptions_[i].count(channel))
        nodes_[i]->on_lcm(channel, data, size, utime);
  }
  size_t self_ = 0;

 private:
  core::LcmLogSink& log_;
  std::vector<core::Node*>& nodes_;
  std::vector<std::set<std::string>>& subscriptions_;
  std::set<std::string> declared_;  // the node's published_channels()
  ReplayStats& st_;
};

// Saturating int64 arithmetic: log times are untrusted, their differences must not overflow.
int64_t sat_sub(int64_t a, int64_t b) {
  int64_t r;
  if (__builtin_sub_overflow(a, b, &r)) return b < 0 ? INT64_MAX : INT64_MIN;
  return r;
}
int64_t sat_add(int64_t a, int64_t b) {
  int64_t r;
  if (__builtin_add_overflow(a, b, &r)) return b > 0 ? INT64_MAX : INT64_MIN;
  return r;
}

class CandumpSink final : public core::CanSink {
 public:
  CandumpSink(can_bus::CandumpLogWriter* w, int64_t& count) : writer_(w), count_(count) {}
  bool send(const can::CanFrame& f) override {
    ++count_;
    return writer_ ? writer_->write(f) : true;
  }

 private:
  can_bus::CandumpLogWriter* writer_;
  int64_t& count_;
};

}  // namespace

ReplayStats run_replay(const ReplayInputs& in, std::vector<core::Node*> nodes,
                       const std::string& out_lcm_log, const std::string& out_candump) {
  ReplayStats st;
  std::unique_ptr<can_bus::CanTransport> can_in;
  if (!in.candump_path.empty()) can_in = can_bus::open_can_transport("candump:" + in.candump_path);
  std::unique_ptr<LcmLogReader> lcm_in;
  if (!in.lcm_log_path.empty()) lcm_in = std::make_unique<LcmLogReader>(in.lcm_log_path);
  if (!can_in && !lcm_in)
    throw std::runtime_error("nothing to replay: give a candump log and/or an LCM log");

  core::LcmLogSink log(out_lcm_log);
  std::unique_ptr<can_bus::CandumpLogWriter> can_out;
  if (!out_candump.empty())
    can_out = std::make_unique<can_bus::CandumpLogWriter>(out_candump, "vcan0");

  std::vector<std::set<std::string>> subs(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i)
    for (const auto& c : nodes[i]->lcm_channels()) subs[i].insert(c);
  // What the replayed nodes produce (their declarations): recorded copies of it are dropped.
  std::set<std::string> produced;
  for (core::Node* n : nodes)
    for (const auto& c : n->published_channels()) produced.insert(c);

  std::vector<std::unique_ptr<RoutingSink>> sinks;
  CandumpSink can_sink(can_out.get(), st.can_frames_out);
  std::vector<core::NodeOutputs> outputs;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const std::vector<std::string> pub = nodes[i]->published_channels();
    sinks.push_back(std::make_unique<RoutingSink>(
        log, nodes, subs, std::set<std::string>(pub.begin(), pub.end()), st));
    sinks.back()->self_ = i;
  }
  for (size_t i = 0; i < nodes.size(); ++i)
    outputs.push_back(core::NodeOutputs{*sinks[i], can_sink});

  // One-event lookahead on each input. Each input's times pass a TimeGate: a stamp that jumps
  // beyond the bound (or goes back) is dropped and counted instead of making every node step
  // through the gap; a consistent new time base (a real gap in the log) is taken after a few
  // events and the nodes' schedules restart there (below).
  const int64_t max_jump_us = static_cast<int64_t>(in.max_time_jump_s * 1e6);
  constexpr int64_t kMaxBackUs = 100000;  // small reordering between interfaces is accepted
  core::TimeGate can_gate(max_jump_us, core::TimeGate::kDefaultResyncAfter, kMaxBackUs);
  core::TimeGate lcm_gate(max_jump_us, core::TimeGate::kDefaultResyncAfter, kMaxBackUs);
  auto admit = [&](core::TimeGate& gate, int64_t t) {
    const core::TimeGate::Verdict v = gate.check(t);
    if (v == core::TimeGate::Verdict::kJump || v == core::TimeGate::Verdict::kBackwards) {
      ++st.time_jumps_rejected;
      return false;
    }
    return true;
  };
  can::CanFrame frame{};
  bool have_frame = false, can_done = !can_in;
  LcmLogRecord record;
  bool have_event = false, lcm_done = !lcm_in;
  auto next_frame = [&] {
    have_frame = false;
    while (!can_done) {
      const int n = can_in->receive(&frame, 1, 0);
      if (n < 0) {
        can_done = true;
        return;
      }
      if (n == 1 && admit(can_gate, frame.timestamp_us)) {
        have_frame = true;
        return;
      }
    }
  };
  auto next_event = [&] {
    have_event = false;
    while (!lcm_done) {
      if (!lcm_in->next(record)) {
        lcm_done = true;
        return;
      }
      if (admit(lcm_gate, record.timestamp_us)) {
        have_event = true;
        return;
      }
    }
  };
  next_frame();
  next_event();

  std::vector<int64_t> next_step(nodes.size(), -1);
  int64_t t0 = -1;
  bool have_last = false;
  auto step_until = [&](int64_t t) {
    // Step nodes at every boundary <= t, boundaries in increasing order across nodes.
    while (true) {
      int best = -1;
      for (size_t i = 0; i < nodes.size(); ++i)
        if (next_step[i] >= 0 && next_step[i] <= t && (best < 0 || next_step[i] < next_step[best]))
          best = static_cast<int>(i);
      if (best < 0) return;
      nodes[best]->step(next_step[best], outputs[best]);
      ++st.steps;
      next_step[best] += nodes[best]->period_us();
    }
  };

  const int64_t skip_us = static_cast<int64_t>(in.start_offset_s * 1e6);
  const int64_t dur_us = static_cast<int64_t>(in.duration_s * 1e6);
  while (have_frame || have_event) {
    const bool take_can = have_frame && (!have_event || frame.timestamp_us <= record.timestamp_us);
    const int64_t t = take_can ? frame.timestamp_us : record.timestamp_us;
    if (t0 < 0) {
      t0 = t;
      st.first_time_us = t;
    }
    if (sat_sub(t, t0) < skip_us) {
      take_can ? next_frame() : next_event();
      continue;
    }
    if (dur_us > 0 && sat_sub(sat_sub(t, t0), skip_us) > dur_us) break;
    if (next_step[0] < 0)
      for (auto& n : next_step) n = t;
    if (have_last && sat_sub(t, st.last_time_us) > max_jump_us) {
      // A gap both inputs agree on: restart the schedules after it instead of stepping through.
      ++st.time_gaps_skipped;
      st.skipped_time_us = sat_add(st.skipped_time_us, sat_sub(t, st.last_time_us));
      for (auto& n : next_step) n = t;
    }
    step_until(t);
    st.last_time_us = t;
    have_last = true;
    if (take_can) {
      ++st.can_frames;
      for (auto* n : nodes)
        if (n->wants_can()) n->on_can(frame);
      next_frame();
    } else {
      ++st.lcm_events_in;
      const std::string& ch = record.channel;
      if (produced.count(ch)) {
        ++st.lcm_events_dropped;
      } else {
        for (size_t i = 0; i < nodes.size(); ++i)
          if (subs[i].count(ch))
            nodes[i]->on_lcm(ch.c_str(), record.data.data(), static_cast<int>(record.data.size()),
                             record.timestamp_us);
      }
      next_event();
    }
  }
  if (can_out) can_out->flush();
  if (can_in) st.candump_malformed_lines = static_cast<int64_t>(can_in->stats().rx_errors);
  if (lcm_in) st.lcm_damage = lcm_in->damage();
  return st;
}

}  // namespace polibot::replay
