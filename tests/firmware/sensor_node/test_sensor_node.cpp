// Sensor-node firmware on the host: own sample rate, quantisation and saturation through the codec,
// rolling counters, 1 Hz heartbeats, refused non-finite readings, no heap.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/firmware/sensor_node.hpp"

namespace pc = polibot::can;
namespace fw = polibot::firmware;
using pc::CanFrame;

namespace {
struct Collected {
  std::vector<pc::DecodedFrame> frames;
  std::map<uint32_t, int> count;
  pc::Decoder decoder;
};
template <class Node>
void drain(Node& node, int64_t now_us, Collected& c) {
  CanFrame out[16];
  const int n = node.poll_tx(now_us, out, 16);
  for (int i = 0; i < n; ++i) {
    pc::DecodedFrame f;
    ASSERT_EQ(c.decoder.decode(out[i], f), pc::Reject::None);
    c.frames.push_back(f);
    ++c.count[out[i].id];
  }
}
}  // namespace

TEST(ImuNode, SamplesAtItsOwnRateWhenFedFaster) {
  fw::ImuNode imu;
  Collected c;
  int latched = 0;
  const double a[3] = {0.1, -0.2, 9.81}, g[3] = {0.01, 0.02, -0.03};
  for (int64_t t = 0; t < 3000000; t += 1000) {  // host feeds at 1 kHz for 3 s
    latched += imu.sample(t, a, g);
    drain(imu, t, c);
  }
  const int64_t period = imu.config().sample_period_us;
  EXPECT_EQ(latched, 3000000 / period);
  EXPECT_EQ(c.count[pc::kIdImuAccel], 3000000 / period);
  EXPECT_EQ(c.count[pc::kIdImuGyro], 3000000 / period);
  EXPECT_EQ(c.count[pc::kIdHeartbeatBase + pc::kNodeImu], 3);  // t = 0, 1, 2 s
  EXPECT_EQ(c.decoder.lost_frames(), 0u);                      // counters roll without gaps
  EXPECT_EQ(imu.samples(), static_cast<uint64_t>(latched));
}

TEST(ImuNode, ConfigurableRate) {
  fw::SensorNodeConfig cfg;
  cfg.sample_period_us = 5000;  // 200 Hz
  fw::ImuNode imu(cfg);
  const double a[3] = {0, 0, 9.81}, g[3] = {0, 0, 0};
  int latched = 0;
  for (int64_t t = 0; t < 1000000; t += 1000) latched += imu.sample(t, a, g);
  EXPECT_EQ(latched, 200);
}

TEST(ImuNode, QuantisesAndSaturatesThroughTheCodec) {
  fw::ImuNode imu;
  Collected c;
  const double a[3] = {1.23456, -50.0, 9.80665}, g[3] = {0.123456, 10.0, -0.00004};
  ASSERT_TRUE(imu.sample(0, a, g));
  drain(imu, 0, c);
  const pc::DecodedFrame* acc = nullptr;
  const pc::DecodedFrame* gyr = nullptr;
  for (const auto& f : c.frames) {
    if (f.kind == pc::FrameKind::ImuAccel) acc = &f;
    if (f.kind == pc::FrameKind::ImuGyro) gyr = &f;
  }
  ASSERT_TRUE(acc && gyr);
  const pc::FrameSpec* as = pc::find_frame(pc::kIdImuAccel);
  const pc::FrameSpec* gs = pc::find_frame(pc::kIdImuGyro);
  EXPECT_NEAR(acc->accel.accel_m_s2[0], a[0], 0.5 * as->signals[0].scale);
  EXPECT_DOUBLE_EQ(acc->accel.accel_m_s2[1], -pc::limits::kAccelM_S2);  // saturated
  EXPECT_NEAR(acc->accel.accel_m_s2[2], a[2], 0.5 * as->signals[2].scale);
  EXPECT_NEAR(gyr->gyro.gyro_rad_s[0], g[0], 0.5 * gs->signals[0].scale);
  EXPECT_DOUBLE_EQ(gyr->gyro.gyro_rad_s[1], pc::limits::kGyroRadS);  // saturated
  EXPECT_NEAR(gyr->gyro.gyro_rad_s[2], g[2], 0.5 * gs->signals[2].scale);
}

TEST(ImuNode, NonFiniteReadingIsRefusedAndReported) {
  fw::ImuNode imu;
  Collected c;
  const double bad[3] = {NAN, 0, 9.81}, g[3] = {0, 0, 0};
  EXPECT_FALSE(imu.sample(0, bad, g));
  drain(imu, 0, c);
  EXPECT_EQ(imu.sample_errors(), 1u);
  EXPECT_EQ(c.count[pc::kIdImuAccel], 0);
  EXPECT_EQ(c.count[pc::kIdImuGyro], 0);  // accel and gyro stay paired: neither is sent
  ASSERT_EQ(c.frames.size(), 1u);         // only the heartbeat
  EXPECT_EQ(c.frames[0].heartbeat.node_state, pc::kNodeStateError);
  const double good[3] = {0, 0, 9.81};
  EXPECT_TRUE(imu.sample(10000, good, g));
  EXPECT_EQ(imu.node_state(), pc::kNodeStateOperational);
}

TEST(ImuNode, QueueOverflowKeepsTheNewestAndCounts) {
  fw::ImuNode imu;
  const double a[3] = {0, 0, 9.81}, g[3] = {0, 0, 0};
  for (int i = 0; i < 10; ++i) imu.sample(i * 10000, a, g);  // 20 frames, queue holds 8
  EXPECT_EQ(imu.tx_overflows(), 12u);
  Collected c;
  drain(imu, 100000, c);
  EXPECT_EQ(c.count[pc::kIdImuAccel], 4);
  EXPECT_EQ(c.count[pc::kIdImuGyro], 4);
}

TEST(LoadCellNode, SamplesQuantisesAndSendsHeartbeats) {
  fw::LoadCellNode lc;
  Collected c;
  for (int64_t t = 0; t < 2000000; t += 1000) {
    const double s = t * 1e-6;
    lc.sample(t, 100.0 * std::sin(s), 400.0 + 10.0 * s, -20.0 * s);
    drain(lc, t, c);
  }
  EXPECT_EQ(c.count[pc::kIdLoadCell], 2000000 / lc.config().sample_period_us);
  EXPECT_EQ(c.count[pc::kIdHeartbeatBase + pc::kNodeLoadCell], 2);
  EXPECT_EQ(c.decoder.lost_frames(), 0u);
  // Last LOADCELL frame carries the value of its sample time, within half an LSB.
  const pc::DecodedFrame* last = nullptr;
  for (const auto& f : c.frames) {
    if (f.kind == pc::FrameKind::LoadCell) last = &f;
  }
  ASSERT_NE(last, nullptr);
  const double s = last->timestamp_us * 1e-6;
  EXPECT_NEAR(last->load_cell.axle_force_x_n, 100.0 * std::sin(s), 0.05 + 1e-9);
  EXPECT_NEAR(last->load_cell.axle_force_z_n, 400.0 + 10.0 * s, 0.05 + 1e-9);
  EXPECT_NEAR(last->load_cell.drive_torque_nm, -20.0 * s, 0.005 + 1e-9);
}

TEST(LoadCellNode, SaturatesAtTheDbcRangeAndRefusesNaN) {
  fw::LoadCellNode lc;
  Collected c;
  ASSERT_TRUE(lc.sample(0, 1e6, -1e6, 1e3));
  drain(lc, 0, c);
  const pc::DecodedFrame& f = c.frames.front();
  ASSERT_EQ(f.kind, pc::FrameKind::LoadCell);
  EXPECT_DOUBLE_EQ(f.load_cell.axle_force_x_n, pc::limits::kAxleForceN);
  EXPECT_DOUBLE_EQ(f.load_cell.axle_force_z_n, -pc::limits::kAxleForceN);
  EXPECT_DOUBLE_EQ(f.load_cell.drive_torque_nm, pc::limits::kDriveTorqueNm);
  EXPECT_FALSE(lc.sample(10000, 0, NAN, 0));
  EXPECT_EQ(lc.sample_errors(), 1u);
}

TEST(SensorNodes, StepsDoNotAllocate) {
  fw::ImuNode imu;
  fw::LoadCellNode lc;
  CanFrame out[16];
  const double a[3] = {0, 0, 9.81}, g[3] = {0, 0, 0.1};
  polibot::core::AllocationScope scope;
  for (int64_t t = 0; t < 2000000; t += 1000) {
    imu.sample(t, a, g);
    lc.sample(t, 1, 2, 3);
    imu.poll_tx(t, out, 16);
    lc.poll_tx(t, out, 16);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(imu.samples(), 200u);
}
