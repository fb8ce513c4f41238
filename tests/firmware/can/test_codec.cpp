// Codec behaviour: round trips of every frame, every rejection path counted by reason, counter
// gaps counted as lost frames, encode refusals, no heap in encode/decode.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/core/alloc_counter.hpp"

namespace pc = polibot::can;
using pc::CanFrame;
using pc::DecodedFrame;
using pc::Reject;

namespace {
// Half an LSB: the quantisation error of a round-trip.
double half_lsb(uint32_t id, const char* signal) {
  const pc::FrameSpec* f = pc::find_frame(id);
  for (int i = 0; i < f->signal_count; ++i) {
    if (std::strcmp(f->signals[i].name, signal) == 0) return 0.5 * f->signals[i].scale + 1e-12;
  }
  ADD_FAILURE() << "no signal " << signal;
  return 0;
}
DecodedFrame decode_ok(pc::Decoder& d, const CanFrame& f) {
  DecodedFrame out{};
  EXPECT_EQ(d.decode(f, out), Reject::None);
  return out;
}
CanFrame valid_frame(pc::Encoder& e) {
  CanFrame f;
  pc::ImuGyro g{{0.1, -0.2, 0.3}};
  EXPECT_TRUE(e.encode(g, f));
  return f;
}
void reseal(CanFrame& f) { f.data[7] = pc::frame_checksum(f.id, f.data); }
}  // namespace

TEST(CanCodec, CrcMatchesSaeJ1850CheckValue) {
  // Standard check value of CRC-8/SAE-J1850 over "123456789" is 0x4B.
  const uint8_t msg[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(pc::crc8_j1850(msg, sizeof msg), 0x4B);
}

TEST(CanCodec, FrameLayoutHasCounterInByte6HighNibbleAndCrcInByte7) {
  pc::Encoder e;
  CanFrame f;
  pc::LoadCell l{1.0, 2.0, 3.0};
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(e.encode(l, f));
  EXPECT_EQ(f.id, pc::kIdLoadCell);
  EXPECT_EQ(f.dlc, 8);
  EXPECT_EQ(f.data[6] >> 4, 2);  // third frame of this id carries counter 2
  uint8_t buf[9] = {static_cast<uint8_t>(f.id & 0xFF), static_cast<uint8_t>(f.id >> 8)};
  std::memcpy(buf + 2, f.data, 7);
  EXPECT_EQ(f.data[7], pc::crc8_j1850(buf, 9));
  // Intel layout: AxleForceX raw 10 in bytes 0..1, little-endian.
  EXPECT_EQ(f.data[0], 10);
  EXPECT_EQ(f.data[1], 0);
}

TEST(CanCodec, MotorCommandRoundTrip) {
  pc::Encoder e;
  pc::Decoder d;
  CanFrame f;
  f.timestamp_us = 123456;
  pc::MotorCommand c{{1.234, -5.678}, true, pc::kModeStop};
  ASSERT_TRUE(e.encode(c, f));
  EXPECT_EQ(f.timestamp_us, 123456);  // encode leaves the timestamp to the caller
  const DecodedFrame out = decode_ok(d, f);
  EXPECT_EQ(out.kind, pc::FrameKind::MotorCommand);
  EXPECT_EQ(out.timestamp_us, 123456);
  EXPECT_NEAR(out.motor_command.speed_target_rad_s[0], 1.234, half_lsb(0x100, "SpeedTargetLeft"));
  EXPECT_NEAR(out.motor_command.speed_target_rad_s[1], -5.678, half_lsb(0x100, "SpeedTargetRight"));
  EXPECT_TRUE(out.motor_command.enable);
  EXPECT_EQ(out.motor_command.mode, pc::kModeStop);
}

TEST(CanCodec, MotorStatusRoundTripBothSides) {
  for (pc::Side side : {pc::Side::Left, pc::Side::Right}) {
    pc::Encoder e;
    pc::Decoder d;
    CanFrame f;
    const uint32_t s = static_cast<uint32_t>(side);
    ASSERT_TRUE(e.encode(pc::MotorStatus1{side, -2000000123, -456.78}, f));
    EXPECT_EQ(f.id, pc::kIdMcStatus1Left + s);
    DecodedFrame o = decode_ok(d, f);
    EXPECT_EQ(o.kind, pc::FrameKind::MotorStatus1);
    EXPECT_EQ(o.status1.side, side);
    EXPECT_EQ(o.status1.encoder_count, -2000000123);
    EXPECT_NEAR(o.status1.motor_speed_rad_s, -456.78, half_lsb(f.id, "MotorSpeed"));

    ASSERT_TRUE(e.encode(pc::MotorStatus2{side, -12.345, 0.5678, 24.123}, f));
    EXPECT_EQ(f.id, pc::kIdMcStatus2Left + s);
    o = decode_ok(d, f);
    EXPECT_EQ(o.status2.side, side);
    EXPECT_NEAR(o.status2.current_a, -12.345, half_lsb(f.id, "Current"));
    EXPECT_NEAR(o.status2.pwm_duty, 0.5678, half_lsb(f.id, "PwmDuty"));
    EXPECT_NEAR(o.status2.bus_voltage_v, 24.123, half_lsb(f.id, "BusVoltage"));

    ASSERT_TRUE(
        e.encode(pc::MotorStatus3{side, -12.0, pc::kFaultCommandWatchdog | pc::kFaultEncoder,
                                  pc::kStateFault},
                 f));
    EXPECT_EQ(f.id, pc::kIdMcStatus3Left + s);
    o = decode_ok(d, f);
    EXPECT_EQ(o.status3.side, side);
    EXPECT_DOUBLE_EQ(o.status3.temperature_c, -12.0);
    EXPECT_EQ(o.status3.faults, pc::kFaultCommandWatchdog | pc::kFaultEncoder);
    EXPECT_EQ(o.status3.state, pc::kStateFault);
  }
}

TEST(CanCodec, SensorFramesRoundTrip) {
  pc::Encoder e;
  pc::Decoder d;
  CanFrame f;
  ASSERT_TRUE(e.encode(pc::ImuAccel{{0.123, -9.81, 32.0}}, f));
  DecodedFrame o = decode_ok(d, f);
  ASSERT_EQ(o.kind, pc::FrameKind::ImuAccel);
  const double accel_in[3] = {0.123, -9.81, 32.0};
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(o.accel.accel_m_s2[i], accel_in[i], half_lsb(f.id, "AccelX"));

  ASSERT_TRUE(e.encode(pc::ImuGyro{{-3.2, 0.00015, 1.5}}, f));
  o = decode_ok(d, f);
  ASSERT_EQ(o.kind, pc::FrameKind::ImuGyro);
  const double gyro_in[3] = {-3.2, 0.00015, 1.5};
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(o.gyro.gyro_rad_s[i], gyro_in[i], half_lsb(f.id, "GyroX"));

  ASSERT_TRUE(e.encode(pc::LoadCell{-123.45, 987.65, 54.321}, f));
  o = decode_ok(d, f);
  ASSERT_EQ(o.kind, pc::FrameKind::LoadCell);
  EXPECT_NEAR(o.load_cell.axle_force_x_n, -123.45, half_lsb(f.id, "AxleForceX"));
  EXPECT_NEAR(o.load_cell.axle_force_z_n, 987.65, half_lsb(f.id, "AxleForceZ"));
  EXPECT_NEAR(o.load_cell.drive_torque_nm, 54.321, half_lsb(f.id, "DriveTorque"));
}

TEST(CanCodec, HeartbeatRoundTripEveryNode) {
  pc::Encoder e;
  pc::Decoder d;
  for (uint8_t node = 1; node <= pc::kNodeIdMax; ++node) {
    CanFrame f;
    ASSERT_TRUE(e.encode(pc::Heartbeat{node, pc::kNodeStateOperational, 4000000000u}, f));
    EXPECT_EQ(f.id, pc::kIdHeartbeatBase + node);
    const DecodedFrame o = decode_ok(d, f);
    ASSERT_EQ(o.kind, pc::FrameKind::Heartbeat);
    EXPECT_EQ(o.heartbeat.node_id, node);
    EXPECT_EQ(o.heartbeat.node_state, pc::kNodeStateOperational);
    EXPECT_EQ(o.heartbeat.uptime_s, 4000000000u);
  }
}

TEST(CanCodec, RandomRoundTripsStayWithinHalfLsb) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  pc::Encoder e;
  pc::Decoder d;
  for (int i = 0; i < 2000; ++i) {
    CanFrame f;
    const pc::LoadCell in{u(rng) * 3276.0, u(rng) * 3276.0, u(rng) * 327.0};
    ASSERT_TRUE(e.encode(in, f));
    const DecodedFrame o = decode_ok(d, f);
    ASSERT_NEAR(o.load_cell.axle_force_x_n, in.axle_force_x_n, 0.05 + 1e-9);
    ASSERT_NEAR(o.load_cell.axle_force_z_n, in.axle_force_z_n, 0.05 + 1e-9);
    ASSERT_NEAR(o.load_cell.drive_torque_nm, in.drive_torque_nm, 0.005 + 1e-9);
  }
  EXPECT_EQ(d.accepted(), 2000u);
  EXPECT_EQ(d.lost_frames(), 0u);
}

TEST(CanCodec, EncodeRefusesNonFiniteAndOutOfRange) {
  pc::Encoder e;
  CanFrame f;
  f.id = 0x7FF;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(e.encode(pc::MotorCommand{{nan, 0.0}, true, 0}, f));
  EXPECT_FALSE(e.encode(pc::MotorCommand{{0.0, 21.0}, true, 0}, f));  // > 20 rad/s
  EXPECT_FALSE(e.encode(pc::MotorCommand{{0.0, 0.0}, true, 2}, f));   // mode 2 undefined
  EXPECT_FALSE(e.encode(pc::MotorStatus2{pc::Side::Left, 0.0, 1.01, 24.0}, f));
  EXPECT_FALSE(e.encode(pc::MotorStatus2{pc::Side::Left, 0.0, 0.0, -1.0}, f));
  EXPECT_FALSE(e.encode(pc::MotorStatus3{pc::Side::Left, 25.0, 0x20, 0}, f));  // reserved bit
  EXPECT_FALSE(e.encode(pc::ImuAccel{{inf, 0.0, 0.0}}, f));
  EXPECT_FALSE(e.encode(pc::Heartbeat{0, 0, 0}, f));
  EXPECT_FALSE(e.encode(pc::Heartbeat{6, 0, 0}, f));
  EXPECT_EQ(f.id, 0x7FFu);                        // nothing produced
  EXPECT_EQ(e.next_counter(pc::kIdMotorCmd), 0);  // refused frames do not use a counter value
  // Within half an LSB of the limit still encodes (rounds onto the limit).
  EXPECT_TRUE(e.encode(pc::MotorStatus2{pc::Side::Left, 0.0, 1.00004, 24.0}, f));
}

TEST(CanCodec, CounterRollsOverAfter15) {
  pc::Encoder e;
  pc::Decoder d;
  for (int i = 0; i < 40; ++i) {
    CanFrame f;
    ASSERT_TRUE(e.encode(pc::ImuAccel{{0, 0, 9.81}}, f));
    const DecodedFrame o = decode_ok(d, f);
    EXPECT_EQ(o.counter, i % 16);
  }
  EXPECT_EQ(d.lost_frames(), 0u);
  EXPECT_EQ(d.accepted(), 40u);
}

TEST(CanCodec, RejectsErrorFrame) {
  pc::Encoder e;
  pc::Decoder d;
  CanFrame f = valid_frame(e);
  f.flags = CanFrame::kFlagError;
  DecodedFrame o;
  EXPECT_EQ(d.decode(f, o), Reject::ErrorFrame);
  EXPECT_EQ(d.rejected(Reject::ErrorFrame), 1u);
  EXPECT_EQ(d.rejected_total(), 1u);
  EXPECT_EQ(d.accepted(), 0u);
}

TEST(CanCodec, RejectsRemoteFrame) {
  pc::Encoder e;
  pc::Decoder d;
  CanFrame f = valid_frame(e);
  f.flags = CanFrame::kFlagRemote;
  DecodedFrame o;
  EXPECT_EQ(d.decode(f, o), Reject::RemoteFrame);
  EXPECT_EQ(d.rejected(Reject::RemoteFrame), 1u);
  EXPECT_EQ(d.rejected_total(), 1u);
}

TEST(CanCodec, RejectsExtendedId) {
  pc::Encoder e;
  pc::Decoder d;
  CanFrame f = valid_frame(e);
  f.flags = CanFrame::kFlagExtended;  // same number, but in the 29-bit id space
  DecodedFrame o;
  EXPECT_EQ(d.decode(f, o), Reject::ExtendedId);
  EXPECT_EQ(d.rejected(Reject::ExtendedId), 1u);
  EXPECT_EQ(d.rejected_total(), 1u);
}

TEST(CanCodec, RejectsUnknownId) {
  pc::Encoder e;
  pc::Decoder d;
  for (uint32_t id : {0x101u, 0x700u, 0x706u, 0x000u}) {
    CanFrame f = valid_frame(e);
    f.id = id;
    reseal(f);
    DecodedFrame o;
    EXPECT_EQ(d.decode(f, o), Reject::UnknownId) << std::hex << id;
  }
  EXPECT_EQ(d.rejected(Reject::UnknownId), 4u);
  EXPECT_EQ(d.rejected_total(), 4u);
}

TEST(CanCodec, RejectsBadDlc) {
  pc::Encoder e;
  pc::Decoder d;
  CanFrame f = valid_frame(e);
  f.dlc = 7;
  DecodedFrame o;
  EXPECT_EQ(d.decode(f, o), Reject::BadDlc);
  EXPECT_EQ(d.rejected(Reject::BadDlc), 1u);
  EXPECT_EQ(d.rejected_total(), 1u);
}

TEST(CanCodec, RejectsEverySingleBitFlipAsBadChecksum) {
  pc::Encoder e;
  pc::Decoder d;
  const CanFrame good = valid_frame(e);
  int n = 0;
  for (int byte = 0; byte < 8; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      CanFrame f = good;
      f.data[byte] ^= static_cast<uint8_t>(1u << bit);
      DecodedFrame o;
      EXPECT_EQ(d.decode(f, o), Reject::BadChecksum) << byte << ":" << bit;
      ++n;
    }
  }
  // The id is covered by the CRC too: a frame moved to another valid id fails.
  CanFrame moved = good;
  moved.id = pc::kIdImuAccel;
  DecodedFrame o;
  EXPECT_EQ(d.decode(moved, o), Reject::BadChecksum);
  EXPECT_EQ(d.rejected(Reject::BadChecksum), static_cast<uint64_t>(n + 1));
  EXPECT_EQ(d.accepted(), 0u);
}

TEST(CanCodec, RejectsRepeatedCounter) {
  pc::Encoder e;
  pc::Decoder d;
  const CanFrame f = valid_frame(e);
  decode_ok(d, f);
  DecodedFrame o;
  EXPECT_EQ(d.decode(f, o), Reject::RepeatedCounter);  // the same frame again (duplicate)
  EXPECT_EQ(d.rejected(Reject::RepeatedCounter), 1u);
  EXPECT_EQ(d.accepted(), 1u);
  // Another id is tracked separately: its first frame is fine even with counter 0.
  CanFrame other;
  ASSERT_TRUE(e.encode(pc::ImuAccel{{0, 0, 0}}, other));
  EXPECT_EQ(d.decode(other, o), Reject::None);
}

TEST(CanCodec, RejectsOutOfRangeValues) {
  pc::Encoder e;
  pc::Decoder d;
  DecodedFrame o;
  // Mode = 5 (undefined), counter and CRC valid.
  CanFrame f;
  ASSERT_TRUE(e.encode(pc::MotorCommand{{0, 0}, true, 0}, f));
  pc::insert_bits(f.data, 33, 3, 5);
  reseal(f);
  EXPECT_EQ(d.decode(f, o), Reject::OutOfRange);
  // PwmDuty raw 20000 = 2.0.
  ASSERT_TRUE(e.encode(pc::MotorStatus2{pc::Side::Right, 0, 0, 24}, f));
  pc::insert_bits(f.data, 16, 16, 20000);
  reseal(f);
  EXPECT_EQ(d.decode(f, o), Reject::OutOfRange);
  // Heartbeat on 0x703 claiming node id 4.
  ASSERT_TRUE(e.encode(pc::Heartbeat{3, 1, 10}, f));
  f.data[0] = 4;
  reseal(f);
  EXPECT_EQ(d.decode(f, o), Reject::OutOfRange);
  EXPECT_EQ(d.rejected(Reject::OutOfRange), 3u);
  EXPECT_EQ(d.rejected_total(), 3u);
  // The out-of-range frame was authentic: the next frame of that id shows no gap.
  ASSERT_TRUE(e.encode(pc::MotorCommand{{0, 0}, true, 0}, f));
  EXPECT_EQ(d.decode(f, o), Reject::None);
  EXPECT_EQ(d.lost_frames(), 0u);
}

TEST(CanCodec, CounterGapIsAcceptedAndCountedAsLost) {
  pc::Encoder e;
  pc::Decoder d;
  CanFrame f;
  ASSERT_TRUE(e.encode(pc::ImuAccel{{0, 0, 9.81}}, f));  // counter 0
  decode_ok(d, f);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(e.encode(pc::ImuAccel{{0, 0, 9.81}}, f));  // 1, 2 lost
  const DecodedFrame o = decode_ok(d, f);                                            // counter 3
  EXPECT_EQ(o.counter, 3);
  EXPECT_EQ(d.lost_frames(), 2u);
  // A gap across the wrap: last 3, next seen 1 -> 13 lost (4..15, 0).
  for (int i = 0; i < 14; ++i) ASSERT_TRUE(e.encode(pc::ImuAccel{{0, 0, 9.81}}, f));
  EXPECT_EQ(decode_ok(d, f).counter, 1);
  EXPECT_EQ(d.lost_frames(), 2u + 13u);
  EXPECT_EQ(d.accepted(), 3u);
  EXPECT_EQ(d.rejected_total(), 0u);
}

TEST(CanCodec, RejectNamesAreDistinct) {
  for (size_t i = 0; i < pc::kRejectCount; ++i) {
    for (size_t j = i + 1; j < pc::kRejectCount; ++j) {
      EXPECT_STRNE(pc::reject_name(static_cast<Reject>(i)),
                   pc::reject_name(static_cast<Reject>(j)));
    }
  }
  EXPECT_STREQ(pc::reject_name(Reject::BadChecksum), "bad_checksum");
}

TEST(CanCodec, EncodeAndDecodeDoNotAllocate) {
  pc::Encoder e;
  pc::Decoder d;
  CanFrame frames[8];
  DecodedFrame o;
  polibot::core::AllocationScope scope;
  for (int i = 0; i < 100; ++i) {
    e.encode(pc::MotorCommand{{0.1 * i / 100.0, -0.2}, true, 0}, frames[0]);
    e.encode(pc::MotorStatus1{pc::Side::Left, i, 1.0}, frames[1]);
    e.encode(pc::MotorStatus2{pc::Side::Right, 1.0, 0.1, 24.0}, frames[2]);
    e.encode(pc::MotorStatus3{pc::Side::Left, 30.0, 0, 1}, frames[3]);
    e.encode(pc::ImuAccel{{0, 0, 9.81}}, frames[4]);
    e.encode(pc::ImuGyro{{0, 0, 0.1}}, frames[5]);
    e.encode(pc::LoadCell{1, 2, 3}, frames[6]);
    e.encode(pc::Heartbeat{5, 1, 7}, frames[7]);
    for (const CanFrame& f : frames) d.decode(f, o);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(d.accepted(), 800u);
}
