#include <gtest/gtest.h>

#include <polibot/sensor_summary_t.hpp>
#include <polibot/terrain_class_t.hpp>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/core/lcm_sinks.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/proprio/proprio_node.hpp"
#include "synthetic_rover.hpp"
#include "test_util.hpp"

using namespace polibot;
using namespace polibot::proprio;
using polibot::proprio::testing::Segment;
using polibot::proprio::testing::synth_drive;

namespace {
const std::string kParams = POLIBOT_SOURCE_DIR "/onboard/proprio/params/proprio.yaml";

ProprioConfig config() {
  ProprioConfig c = load_proprio_params(kParams);
  c.model_path.clear();
  return c;
}

// Drives the node like the runner: frames with timestamp <= tick, then step(tick).
void drive(core::Node& node, const std::vector<can::CanFrame>& frames, core::NodeOutputs& out,
           int64_t t_from = INT64_MIN, int64_t t_to = INT64_MAX) {
  size_t i = 0;
  const int64_t first = frames.front().timestamp_us;
  for (int64_t tick = first; tick <= frames.back().timestamp_us; tick += node.period_us()) {
    while (i < frames.size() && frames[i].timestamp_us <= tick) {
      if (frames[i].timestamp_us >= t_from && frames[i].timestamp_us < t_to) node.on_can(frames[i]);
      ++i;
    }
    node.step(tick, out);
  }
}

struct Outputs {
  core::RecordingSink lcm;
  core::RecordingCanSink can;
  core::NodeOutputs out{lcm, can};
};
}  // namespace

TEST(ProprioNode, DefaultParameterFileLoads) {
  const ProprioConfig c = load_proprio_params(kParams);
  EXPECT_EQ(c.pipeline.rate_hz, 100);
  EXPECT_EQ(c.pipeline.window_samples, 200);
  EXPECT_GT(c.pipeline.hop_samples, 0);
  EXPECT_GT(c.pipeline.vehicle.torque_per_amp_nm_a, 0);
  EXPECT_EQ(c.sensor_every_steps, 5);
}

TEST(ProprioNode, UnknownParameterIsAnErrorNamingTheKey) {
  auto r = core::ParamReader::from_string(
      "sample_rate_hz: 100\nwindow_s: 2\nhop_s: 1\nsensor_publish_hz: 20\nstale_timeout_s: 0.05\n"
      "max_abs_z: 10\nbogus: 1\nvehicle: {sprocket_radius_m: 0.1, gear_ratio: 30, "
      "motor_torque_constant_nm_per_a: 0.06, gearbox_efficiency: 0.9, motor_efficiency: 0.85, "
      "track_vertical_stiffness_n_per_mm: 1000, fz_min_n: 5, min_speed_m_s: 0.005}\n",
      "inline");
  try {
    read_proprio_params(r);
    FAIL() << "no error";
  } catch (const core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("bogus"), std::string::npos) << e.what();
  }
}

TEST(ProprioNode, PublishesSensorsAt20HzAndTerrainPerHop) {
  ProprioNode node(config(), std::nullopt);
  EXPECT_TRUE(node.wants_can());
  EXPECT_EQ(node.period_us(), 10000);
  Outputs o;
  const auto log = synth_drive({{0, 10.0}}, 0.1, 1);
  drive(node, log.frames, o.out);
  const auto sensors = o.lcm.decode_all<sensor_summary_t>(msgs::kSensors);
  const auto terrain = o.lcm.decode_all<terrain_class_t>(msgs::kTerrain);
  EXPECT_NEAR(static_cast<double>(sensors.size()), 20 * 10, 1);
  EXPECT_NEAR(static_cast<double>(terrain.size()), 10, 1);
  const sensor_summary_t& s = sensors.back();
  EXPECT_NEAR(s.accel_m_s2[2], 9.81, 1.0);
  EXPECT_NEAR(s.sprocket_speed_rad_s[0], 1.0, 0.2);  // 0.1 m/s on a 0.1 m sprocket
  EXPECT_NEAR(s.bus_voltage_v[1], 24.0, 0.5);
  EXPECT_NEAR(s.motor_temp_c[0], 35.0, 1e-9);
  EXPECT_GT(s.frames_ok, 0);
  EXPECT_EQ(s.frames_rejected, 0);
  for (int i = 0; i < 5; ++i) EXPECT_LT(s.sample_age_us[i], 20000) << i;
  // No model: every window is UNKNOWN with reason NO_MODEL (after warm-up).
  EXPECT_EQ(terrain.front().reason, +terrain_class_t::REASON_NO_MODEL);
  EXPECT_EQ(terrain.back().reason, +terrain_class_t::REASON_NO_MODEL);
  EXPECT_EQ(terrain.back().class_id, +terrain_class_t::CLASS_UNKNOWN);
  EXPECT_EQ(terrain.back().class_name, "unknown");
}

TEST(ProprioNode, ClassifiesWithAModelAndReportsDifficulty) {
  // S8M2 (sigma of a_z) separates the synthetic materials: 0.15, 0.7, 0.35 m/s^2.
  Model m = polibot::proprio::testing::one_feature_model(kAz * 4 + 1, {"paved", "sand", "gravel"},
                                                         0.15f, 0.05f);
  ProprioNode node(config(), m);
  Outputs o;
  const auto log = synth_drive({{1, 6.0}}, 0.1, 2);  // gravel: sigma 0.7 -> z ~ 11
  drive(node, log.frames, o.out);
  const auto terrain = o.lcm.decode_all<terrain_class_t>(msgs::kTerrain);
  ASSERT_GE(terrain.size(), 3u);
  const terrain_class_t& t = terrain.back();
  EXPECT_EQ(t.reason, +terrain_class_t::REASON_OUT_OF_RANGE);  // z ~ 11 > max_abs_z 10: no guess
  // The same window with a model that covers it: classified as gravel, medium difficulty.
  m.scale = {0.2f};  // z(gravel) ~ 2.75 -> nearest class index 2
  ProprioNode node2(config(), m);
  Outputs o2;
  drive(node2, log.frames, o2.out);
  const auto t2 = o2.lcm.decode_all<terrain_class_t>(msgs::kTerrain).back();
  EXPECT_EQ(t2.reason, +terrain_class_t::REASON_OK);
  EXPECT_EQ(t2.class_name, "gravel");
  // The temporal filter, published next to the raw decision, agrees on a steady terrain.
  EXPECT_EQ(t2.filtered_class_id, t2.class_id);
  EXPECT_EQ(t2.filtered_class_name, "gravel");
  EXPECT_EQ(t2.filtered_difficulty, +terrain_class_t::DIFFICULTY_MEDIUM);
  EXPECT_GT(t2.filtered_probability, 0.5);
  EXPECT_LE(t2.filtered_probability, 1.0);
  EXPECT_EQ(t2.difficulty, +terrain_class_t::DIFFICULTY_MEDIUM);
  EXPECT_EQ(t2.n_classes, 3);
  EXPECT_EQ(t2.n_pairs, 3);
  EXPECT_EQ(t2.votes[2], 2);
  EXPECT_EQ(t2.n_features, 1);
  EXPECT_NEAR(t2.features[0], 0.7, 0.1);
  EXPECT_EQ(t2.n_samples, 200);
  EXPECT_EQ(t2.utime - t2.window_start_utime, 199 * 10000);
  EXPECT_GT(t2.confidence, 0.0);
}

TEST(ProprioNode, MissingLoadCellGivesUnknownWithReason) {
  Model m = polibot::proprio::testing::one_feature_model(kFz * 4, {"paved", "sand"}, 240.f, 10.f);
  ProprioNode node(config(), m);
  Outputs o;
  auto log = synth_drive({{0, 5.0}}, 0.1, 3);
  std::vector<can::CanFrame> no_lc;
  for (const auto& f : log.frames)
    if (f.id != can::kIdLoadCell) no_lc.push_back(f);
  drive(node, no_lc, o.out);
  const auto t = o.lcm.decode_all<terrain_class_t>(msgs::kTerrain).back();
  EXPECT_EQ(t.reason, +terrain_class_t::REASON_MISSING_SENSOR);
  EXPECT_EQ(t.class_id, +terrain_class_t::CLASS_UNKNOWN);
  EXPECT_NE(t.reason_detail.find("load cell"), std::string::npos) << t.reason_detail;
}

TEST(ProprioNode, StaleImuGivesUnknownThenRecovers) {
  Model m = polibot::proprio::testing::one_feature_model(kAz * 4, {"paved", "sand"}, 9.81f, 1.f);
  ProprioNode node(config(), m);
  Outputs o;
  const auto log = synth_drive({{0, 12.0}}, 0.1, 4);
  const int64_t t0 = log.frames.front().timestamp_us;
  std::vector<can::CanFrame> gap;  // IMU silent from 4 s to 5 s
  for (const auto& f : log.frames)
    if (!((f.id == can::kIdImuAccel || f.id == can::kIdImuGyro) && f.timestamp_us >= t0 + 4000000 &&
          f.timestamp_us < t0 + 5000000))
      gap.push_back(f);
  drive(node, gap, o.out);
  const auto t = o.lcm.decode_all<terrain_class_t>(msgs::kTerrain);
  int stale = 0;
  for (const auto& w : t) stale += w.reason == terrain_class_t::REASON_STALE_SENSOR;
  EXPECT_GE(stale, 2);
  EXPECT_EQ(t.back().reason, +terrain_class_t::REASON_OK);
  EXPECT_EQ(t.back().class_name, "paved");
}

// Issue 16 ("a CAN node silent"): a node seen before and silent longer than node_silent_timeout_s
// makes the health DEGRADED with the reason (which node, for how long) and is counted per node;
// the problem clears when its frames come back.
TEST(ProprioNode, SilentCanNodeIsAHealthProblemCountedPerNodeThenClears) {
  ProprioNode node(config(), std::nullopt);
  Outputs o;
  const auto log = synth_drive({{0, 8.0}}, 0.1, 4);
  const int64_t t0 = log.frames.front().timestamp_us;
  auto silent_steps = [&](const std::string& name) {
    core::Counter c[64];
    const int n = node.counters(c, 64);
    for (int i = 0; i < n; ++i)
      if (name == c[i].name) return c[i].value;
    return int64_t{-1};
  };
  size_t i = 0;
  bool problem_at_5_5 = false, problem_at_4_3 = true;
  std::string detail;
  for (int64_t tick = t0; tick <= log.frames.back().timestamp_us; tick += node.period_us()) {
    for (; i < log.frames.size() && log.frames[i].timestamp_us <= tick; ++i) {
      const auto& f = log.frames[i];
      const bool imu = f.id == can::kIdImuAccel || f.id == can::kIdImuGyro ||
                       f.id == can::kIdHeartbeatBase + can::kNodeImu;
      if (!(imu && f.timestamp_us >= t0 + 4000000 && f.timestamp_us < t0 + 6000000))
        node.on_can(f);  // the IMU node is silent from 4 s to 6 s
    }
    node.step(tick, o.out);
    if (tick == t0 + 4300000) problem_at_4_3 = node.health_problem() != nullptr;
    if (tick == t0 + 5500000 && node.health_problem()) {
      problem_at_5_5 = true;
      detail = node.health_problem();
    }
  }
  EXPECT_FALSE(problem_at_4_3);  // 0.3 s < node_silent_timeout_s (0.5 s)
  EXPECT_TRUE(problem_at_5_5);
  EXPECT_NE(detail.find("STALE_SENSOR"), std::string::npos) << detail;
  EXPECT_NE(detail.find("imu"), std::string::npos) << detail;
  EXPECT_EQ(detail.find("motor"), std::string::npos) << detail;
  EXPECT_EQ(node.health_problem(), nullptr);                  // the IMU is back
  EXPECT_NEAR(silent_steps("can_silent_steps_imu"), 150, 3);  // 4.5 s .. 6 s at 100 Hz
  EXPECT_EQ(silent_steps("can_silent_steps_motor_left"), 0);
  EXPECT_EQ(silent_steps("can_silent_steps_loadcell"), 0);
}

TEST(ProprioNode, StandingStillGivesNotMoving) {
  Model m = polibot::proprio::testing::one_feature_model(kAz * 4, {"paved", "sand"}, 9.81f, 1.f);
  ProprioNode node(config(), m);
  Outputs o;
  drive(node, synth_drive({{0, 4.0}}, 0.0, 5).frames, o.out);
  const auto t = o.lcm.decode_all<terrain_class_t>(msgs::kTerrain).back();
  EXPECT_EQ(t.reason, +terrain_class_t::REASON_NOT_MOVING);
  EXPECT_EQ(t.class_id, +terrain_class_t::CLASS_UNKNOWN);
}

TEST(ProprioNode, CorruptFramesAreRejectedAndCounted) {
  ProprioNode node(config(), std::nullopt);
  Outputs o;
  auto log = synth_drive({{0, 1.0}}, 0.1, 6);
  for (size_t i = 0; i < log.frames.size(); i += 7) log.frames[i].data[7] ^= 0x5A;  // bad CRC
  drive(node, log.frames, o.out);
  core::Counter c[16];
  const int n = node.counters(c, 16);
  int64_t ok = -1, bad = -1;
  for (int i = 0; i < n; ++i) {
    if (std::string(c[i].name) == "can_rx_ok") ok = c[i].value;
    if (std::string(c[i].name) == "can_rx_rejected") bad = c[i].value;
  }
  // Frames after the last tick are never delivered.
  const int64_t first = log.frames.front().timestamp_us;
  const int64_t last_tick = first + (log.frames.back().timestamp_us - first) / 10000 * 10000;
  int64_t delivered = 0, corrupted = 0;
  for (size_t i = 0; i < log.frames.size(); ++i)
    if (log.frames[i].timestamp_us <= last_tick) {
      ++delivered;
      corrupted += (i % 7 == 0);
    }
  EXPECT_EQ(bad, corrupted);
  EXPECT_EQ(ok + bad, delivered);
}

TEST(ProprioNode, IncompatibleModelFileIsRefusedAtInit) {
  const std::string path = std::string(POLIBOT_BINARY_DIR) + "/test_proprio_bad_window.pbtm";
  polibot::proprio::testing::one_feature_model(kAz * 4, {"a", "b"}, 0.f, 1.f, /*window=*/150)
      .save(path);
  ProprioConfig c = load_proprio_params(kParams);
  c.model_path = path;
  try {
    load_configured_model(c);
    FAIL() << "no error";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("window"), std::string::npos) << e.what();
  }
  c.model_path = path + ".absent";
  EXPECT_FALSE(load_configured_model(c).has_value());
  c.require_model = true;
  EXPECT_THROW(load_configured_model(c), ModelError);
}

TEST(ProprioNode, SteadyStateAllocatesNothing) {
  Model m = polibot::proprio::testing::one_feature_model(kAz * 4 + 1, {"paved", "gravel", "sand"},
                                                         0.0225f, 0.2f);
  ProprioNode node(config(), m);
  Outputs o;
  const auto log = synth_drive({{0, 3.0}, {2, 5.0}}, 0.1, 7);
  const int64_t split = log.frames.front().timestamp_us + 3000000;
  std::vector<can::CanFrame> warm, steady;
  for (const auto& f : log.frames) (f.timestamp_us < split ? warm : steady).push_back(f);
  drive(node, warm, o.out);  // warm-up: first publish of each channel, window filled
  o.lcm.clear();
  // RecordingSink itself allocates to store messages: count only the node's work by replaying
  // into a sink that drops them.
  struct NullSink final : core::MessageSink {
    int n = 0;
    void publish_raw(const char*, const uint8_t*, int, int64_t) override { ++n; }
  };
  auto null_sink = std::make_unique<NullSink>();
  core::NodeOutputs out{*null_sink, o.can};
  size_t i = 0;
  const int64_t first = steady.front().timestamp_us;
  const int64_t windows_before = node.windows();
  core::AllocationScope scope;
  for (int64_t tick = first; tick <= steady.back().timestamp_us; tick += node.period_us()) {
    while (i < steady.size() && steady[i].timestamp_us <= tick) node.on_can(steady[i++]);
    node.step(tick, out);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GE(node.windows() - windows_before, 4);
  EXPECT_GT(null_sink->n, 100);
}
