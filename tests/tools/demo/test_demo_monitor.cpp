// Issue 16: polibot-demo-monitor decodes into a scratch copy, checks, then applies; every
// rejection is counted per channel and reason, and summary.json stays valid JSON whatever the
// strings and numbers on the bus. Each case below crashed, read out of bounds, ended the run or
// wrote invalid JSON before.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "monitor.hpp"
#include "polibot/msgs/channels.hpp"

using namespace polibot;
using polibot::demo::Monitor;
using polibot::demo::Reject;

namespace {
template <class M>
std::vector<uint8_t> encode(const M& m) {
  std::vector<uint8_t> b(m.getEncodedSize());
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}
template <class M>
void send(Monitor& mon, const char* channel, const M& m) {
  const auto b = encode(m);
  mon.on_message(channel, b.data(), static_cast<int>(b.size()));
}
void put_i32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  b[at] = v >> 24;
  b[at + 1] = (v >> 16) & 0xFF;
  b[at + 2] = (v >> 8) & 0xFF;
  b[at + 3] = v & 0xFF;
}
health_t health(const std::string& process, const std::string& detail) {
  health_t h{};
  h.process = process;
  h.detail = detail;
  h.state = health_t::STATE_DEGRADED;
  return h;
}
sim_ground_truth_t truth(int64_t utime) {
  sim_ground_truth_t t{};
  t.utime = utime;
  t.pose.orientation[0] = 1;
  return t;
}
}  // namespace

TEST(DemoMonitorInput, HealthStringsAreCheckedAndEscaped) {
  Monitor mon;
  send(mon, msgs::kHealth, health("proprio", "STALE_SENSOR: \"imu\" \\ silent"));
  send(mon, msgs::kHealth, health("bad\nname", "x"));
  send(mon, msgs::kHealth, health("", "x"));
  send(mon, msgs::kHealth, health("ctl", std::string("a\x01") + "b"));
  EXPECT_EQ(mon.rejects().count(msgs::kHealth, Reject::kBadString), 3);
  const std::string s = mon.summary_json(-1, "planner finished");
  EXPECT_NE(s.find("\"detail\": \"STALE_SENSOR: \\\"imu\\\" \\\\ silent\""), std::string::npos)
      << s;
  EXPECT_EQ(s.find("bad\nname"), std::string::npos);
  EXPECT_NE(s.find("\"input_rejects\": {\"total\": 3, \"POLIBOT_HEALTH\": {\"bad_string\": 3}}"),
            std::string::npos)
      << s;
}

TEST(DemoMonitorInput, StringLengthsOutsideTheMessageAreUndecodableNotACrash) {
  Monitor mon;
  auto b = encode(health("sim", "ok"));
  put_i32(b, 16, 0);  // process length 0: lcm-gen's decode threw std::length_error
  mon.on_message(msgs::kHealth, b.data(), static_cast<int>(b.size()));
  put_i32(b, 16, 0x80000000u);  // INT32_MIN: a 2 GB copy beyond the buffer
  mon.on_message(msgs::kHealth, b.data(), static_cast<int>(b.size()));
  planner_status_t st{};
  st.reason_detail = "ok";
  auto p = encode(st);
  put_i32(p, 18, 0x80000000u);  // reason_detail: after hash, utime, state, reason
  mon.on_message(msgs::kPlannerStatus, p.data(), static_cast<int>(p.size()));
  mon.on_message(msgs::kPlannerStatus, p.data(), 3);  // truncated
  EXPECT_EQ(mon.rejects().count(msgs::kHealth, Reject::kUndecodable), 2);
  EXPECT_EQ(mon.rejects().count(msgs::kPlannerStatus, Reject::kUndecodable), 2);
  EXPECT_FALSE(mon.finished());
}

TEST(DemoMonitorInput, PathPointCountBeyondTheArrayIsRejected) {
  Monitor mon;
  path_t p{};
  p.n_points = 2000;  // the arrays hold 1024: the monitor read x_m[1999]
  send(mon, msgs::kPathGlobal, p);
  p.n_points = -3;
  send(mon, msgs::kPathGlobal, p);
  p.n_points = 2;
  p.x_m[1] = std::nanf("");
  send(mon, msgs::kPathGlobal, p);
  EXPECT_EQ(mon.rejects().count(msgs::kPathGlobal, Reject::kOutOfRange), 2);
  EXPECT_EQ(mon.rejects().count(msgs::kPathGlobal, Reject::kNonFinite), 1);
}

TEST(DemoMonitorInput, TruthMaterialOutOfRangeAndTimeJumpsAreRejected) {
  Monitor mon;
  send(mon, msgs::kSimTruth, truth(1000000));
  auto bad = truth(1010000);
  bad.material[0] = bad.material[1] = 7;  // indexed a 3-entry name table when labelling windows
  send(mon, msgs::kSimTruth, bad);
  send(mon, msgs::kSimTruth, truth(1000000 + 10000000000000LL));  // +1e13 us ended the run
  send(mon, msgs::kSimTruth, truth(500000));                      // backwards
  send(mon, msgs::kSimTruth, truth(2000000));
  EXPECT_EQ(mon.rejects().count(msgs::kSimTruth, Reject::kOutOfRange), 1);
  EXPECT_EQ(mon.rejects().count(msgs::kSimTruth, Reject::kTime), 2);
  EXPECT_DOUBLE_EQ(mon.sim_time_s(), 1.0);
}

TEST(DemoMonitorInput, NonFiniteStatusIsRejectedAndTheSummaryHasNoNan) {
  Monitor mon;
  planner_status_t st{};
  st.state = planner_status_t::STATE_DRIVING;
  st.distance_to_goal_m = std::nan("");
  send(mon, msgs::kPlannerStatus, st);
  st.distance_to_goal_m = 10;
  st.state = 42;
  send(mon, msgs::kPlannerStatus, st);
  st.state = planner_status_t::STATE_GOAL_REACHED;
  send(mon, msgs::kPlannerStatus, st);
  EXPECT_EQ(mon.rejects().count(msgs::kPlannerStatus, Reject::kNonFinite), 1);
  EXPECT_EQ(mon.rejects().count(msgs::kPlannerStatus, Reject::kOutOfRange), 1);
  EXPECT_TRUE(mon.reached());
  const std::string s = mon.summary_json(-1, "planner finished");
  EXPECT_EQ(s.find("nan"), std::string::npos) << s;
}

TEST(DemoMonitorInput, TablesKeyedByNamesFromTheBusAreBounded) {
  Monitor mon;
  for (int i = 0; i < 40; ++i) send(mon, msgs::kHealth, health("p" + std::to_string(i), ""));
  send(mon, msgs::kHealth, health("p0", "again"));  // a known process is still updated
  EXPECT_EQ(mon.rejects().count(msgs::kHealth, Reject::kTooMany), 40 - demo::kMaxProcesses);
  terrain_class_t t{};
  t.class_id = terrain_class_t::CLASS_UNKNOWN;
  t.class_name = t.filtered_class_name = "unknown";
  for (int i = 0; i < 100; ++i) {
    t.reason_detail = "reason " + std::string(1, static_cast<char>('A' + i % 26)) +
                      std::string(1, static_cast<char>('a' + i / 26));
    send(mon, msgs::kTerrain, t);
  }
  // the same reason with other numbers is one entry
  t.reason_detail = "stale in 12 samples (limit 10): IMU gyro";
  send(mon, msgs::kTerrain, t);
  t.reason_detail = "stale in 7 samples (limit 10): IMU gyro";
  send(mon, msgs::kTerrain, t);
  const std::string s = mon.summary_json(-1, "x");
  EXPECT_NE(s.find("\"other\": " + std::to_string(102 - (demo::kMaxReasons - 1))),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("\"detail\": \"again\""), std::string::npos);
}

TEST(DemoMonitorInput, UnknownWindowReasonsAreCountedPerKind) {
  Monitor mon;
  terrain_class_t t{};
  t.class_id = terrain_class_t::CLASS_UNKNOWN;
  t.class_name = t.filtered_class_name = "unknown";
  for (const char* d : {"12 samples out of range (x)", "3 samples out of range (x)",
                        "feature S10M4 is 14.9 sd from the training mean (limit 10.0)",
                        "feature S3M2 is -12.6 sd from the training mean (limit 10.0)"}) {
    t.reason_detail = d;
    send(mon, msgs::kTerrain, t);
  }
  const std::string s = mon.summary_json(-1, "x");
  EXPECT_NE(s.find("\"# samples out of range (x)\": 2"), std::string::npos) << s;
  EXPECT_NE(s.find("\"feature S#M# is # sd from the training mean (limit #)\": 2"),
            std::string::npos)
      << s;
}

TEST(DemoMonitorInput, JsonStringEscapesEverythingJsonNeeds) {
  EXPECT_EQ(demo::json_string("a\"b\\c\n\x01"), "\"a\\\"b\\\\c\\u000a\\u0001\"");
}

// Issue 19: every replan the planner reports is a replan_events item (costs parsed from the
// terrain detail, the detail escaped), and the table is bounded.
TEST(DemoMonitorFeedback, ReplansAreListedWithTheirCostsAndTheTableIsBounded) {
  Monitor mon;
  send(mon, msgs::kSimTruth, truth(1000000));
  planner_status_t st{};
  st.state = planner_status_t::STATE_DRIVING;
  st.distance_to_goal_m = 50;
  send(mon, msgs::kPlannerStatus, st);
  st.n_replans = 1;
  st.reason = planner_status_t::REASON_COST_INCREASE;
  st.reason_detail =
      "terrain: sand felt \"here\", remaining cost 0.405 -> 0.685 (+0.280), "
      "new path 0.796; replanned";
  send(mon, msgs::kPlannerStatus, st);
  std::string s = mon.summary_json(-1, "x");
  EXPECT_NE(s.find("\"reason\": \"COST_INCREASE\""), std::string::npos) << s;
  EXPECT_NE(
      s.find("\"cost_before\": 0.4050, \"cost_after_felt\": 0.6850, \"cost_new_path\": 0.7960"),
      std::string::npos)
      << s;
  EXPECT_NE(s.find("sand felt \\\"here\\\""), std::string::npos) << s;
  for (int k = 2; k < 200; ++k) {
    st.n_replans = k;
    send(mon, msgs::kPlannerStatus, st);
  }
  s = mon.summary_json(-1, "x");
  size_t items = 0;
  for (size_t at = s.find("\"t_s\""); at != std::string::npos; at = s.find("\"t_s\"", at + 1))
    ++items;
  EXPECT_EQ(items, 64u);
  EXPECT_NE(s.find("\"replan_events_dropped\": 135"), std::string::npos) << s;
}
