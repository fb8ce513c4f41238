// Table-driven codec for the Polibot CAN protocol. The tables below are the DBC in C++: the
// cantools test (tests/firmware/can) checks every frame and signal against
// firmware/can/polibot.dbc. Written by hand rather than generated because the codec must be
// heap-free, exception-free and count rejections by reason, which generic DBC code generators
// (cantools' C generator included) do not do for counters and checksums.
#include "polibot/can/polibot_codec.hpp"

#include <cmath>
#include <cstring>

namespace polibot::can {
namespace {

constexpr double kI16Min = -32768.0, kI16Max = 32767.0;

// clang-format off
#define POLIBOT_COUNTER_CHECKSUM                                                      \
  {"Counter", kCounterStartBit, kCounterLength, false, 1.0, 0.0, 0.0, 15.0, ""},     \
  {"Checksum", kChecksumStartBit, kChecksumLength, false, 1.0, 0.0, 0.0, 255.0, ""}
// clang-format on

const SignalSpec kMotorCmdSignals[] = {
    {"SpeedTargetLeft", 0, 16, true, 0.001, 0.0, -limits::kSpeedTargetRadS,
     limits::kSpeedTargetRadS, "rad/s"},
    {"SpeedTargetRight", 16, 16, true, 0.001, 0.0, -limits::kSpeedTargetRadS,
     limits::kSpeedTargetRadS, "rad/s"},
    {"Enable", 32, 1, false, 1.0, 0.0, 0.0, 1.0, ""},
    {"Mode", 33, 3, false, 1.0, 0.0, 0.0, limits::kModeMax, ""},
    POLIBOT_COUNTER_CHECKSUM};
const SignalSpec kStatus1Signals[] = {
    {"EncoderCount", 0, 32, true, 1.0, 0.0, -2147483648.0, 2147483647.0, "counts"},
    {"MotorSpeed", 32, 16, true, 0.1, 0.0, -limits::kMotorSpeedRadS, limits::kMotorSpeedRadS,
     "rad/s"},
    POLIBOT_COUNTER_CHECKSUM};
const SignalSpec kStatus2Signals[] = {
    {"Current", 0, 16, true, 0.01, 0.0, -limits::kCurrentA, limits::kCurrentA, "A"},
    {"PwmDuty", 16, 16, true, 0.0001, 0.0, -limits::kPwmDuty, limits::kPwmDuty, ""},
    {"BusVoltage", 32, 16, false, 0.001, 0.0, 0.0, limits::kBusVoltageMaxV, "V"},
    POLIBOT_COUNTER_CHECKSUM};
const SignalSpec kStatus3Signals[] = {
    {"Temperature", 0, 8, false, 1.0, -40.0, limits::kTemperatureMinC, limits::kTemperatureMaxC,
     "degC"},
    {"Faults", 8, 8, false, 1.0, 0.0, 0.0, limits::kFaultsMax, ""},
    {"State", 16, 4, false, 1.0, 0.0, 0.0, limits::kStateMax, ""},
    POLIBOT_COUNTER_CHECKSUM};
const SignalSpec kAccelSignals[] = {
    {"AccelX", 0, 16, true, 0.001, 0.0, kI16Min * 0.001, kI16Max * 0.001, "m/s^2"},
    {"AccelY", 16, 16, true, 0.001, 0.0, kI16Min * 0.001, kI16Max * 0.001, "m/s^2"},
    {"AccelZ", 32, 16, true, 0.001, 0.0, kI16Min * 0.001, kI16Max * 0.001, "m/s^2"},
    POLIBOT_COUNTER_CHECKSUM};
const SignalSpec kGyroSignals[] = {
    {"GyroX", 0, 16, true, 0.0001, 0.0, kI16Min * 0.0001, kI16Max * 0.0001, "rad/s"},
    {"GyroY", 16, 16, true, 0.0001, 0.0, kI16Min * 0.0001, kI16Max * 0.0001, "rad/s"},
    {"GyroZ", 32, 16, true, 0.0001, 0.0, kI16Min * 0.0001, kI16Max * 0.0001, "rad/s"},
    POLIBOT_COUNTER_CHECKSUM};
const SignalSpec kLoadCellSignals[] = {
    {"AxleForceX", 0, 16, true, 0.1, 0.0, kI16Min * 0.1, kI16Max * 0.1, "N"},
    {"AxleForceZ", 16, 16, true, 0.1, 0.0, kI16Min * 0.1, kI16Max * 0.1, "N"},
    {"DriveTorque", 32, 16, true, 0.01, 0.0, kI16Min * 0.01, kI16Max * 0.01, "N*m"},
    POLIBOT_COUNTER_CHECKSUM};
// One signal list per node: NodeId's range is the node's own id, so a heartbeat whose NodeId does
// not match its frame id is OutOfRange.
// clang-format off
#define POLIBOT_HEARTBEAT_SIGNALS(n)                                        \
  {"NodeId", 0, 8, false, 1.0, 0.0, n, n, ""},                              \
  {"NodeState", 8, 8, false, 1.0, 0.0, 0.0, limits::kNodeStateMax, ""},     \
  {"UptimeS", 16, 32, false, 1.0, 0.0, 0.0, 4294967295.0, "s"},             \
  POLIBOT_COUNTER_CHECKSUM
// clang-format on
const SignalSpec kHeartbeat1[] = {POLIBOT_HEARTBEAT_SIGNALS(1.0)};
const SignalSpec kHeartbeat2[] = {POLIBOT_HEARTBEAT_SIGNALS(2.0)};
const SignalSpec kHeartbeat3[] = {POLIBOT_HEARTBEAT_SIGNALS(3.0)};
const SignalSpec kHeartbeat4[] = {POLIBOT_HEARTBEAT_SIGNALS(4.0)};
const SignalSpec kHeartbeat5[] = {POLIBOT_HEARTBEAT_SIGNALS(5.0)};

template <size_t N>
constexpr uint8_t count_of(const SignalSpec (&)[N]) {
  return static_cast<uint8_t>(N);
}

const FrameSpec kFrames[] = {
    {kIdMotorCmd, "MOTOR_CMD", FrameKind::MotorCommand, 0, "ONBOARD", kMotorCmdSignals,
     count_of(kMotorCmdSignals)},
    {kIdMcStatus1Left, "MC_L_STATUS1", FrameKind::MotorStatus1, 0, "MC_L", kStatus1Signals,
     count_of(kStatus1Signals)},
    {kIdMcStatus1Left + 1, "MC_R_STATUS1", FrameKind::MotorStatus1, 1, "MC_R", kStatus1Signals,
     count_of(kStatus1Signals)},
    {kIdMcStatus2Left, "MC_L_STATUS2", FrameKind::MotorStatus2, 0, "MC_L", kStatus2Signals,
     count_of(kStatus2Signals)},
    {kIdMcStatus2Left + 1, "MC_R_STATUS2", FrameKind::MotorStatus2, 1, "MC_R", kStatus2Signals,
     count_of(kStatus2Signals)},
    {kIdMcStatus3Left, "MC_L_STATUS3", FrameKind::MotorStatus3, 0, "MC_L", kStatus3Signals,
     count_of(kStatus3Signals)},
    {kIdMcStatus3Left + 1, "MC_R_STATUS3", FrameKind::MotorStatus3, 1, "MC_R", kStatus3Signals,
     count_of(kStatus3Signals)},
    {kIdImuAccel, "IMU_ACCEL", FrameKind::ImuAccel, 0, "IMU", kAccelSignals,
     count_of(kAccelSignals)},
    {kIdImuGyro, "IMU_GYRO", FrameKind::ImuGyro, 0, "IMU", kGyroSignals, count_of(kGyroSignals)},
    {kIdLoadCell, "LOADCELL", FrameKind::LoadCell, 0, "LOADCELL", kLoadCellSignals,
     count_of(kLoadCellSignals)},
    {kIdHeartbeatBase + 1, "HEARTBEAT_MC_L", FrameKind::Heartbeat, 1, "MC_L", kHeartbeat1,
     count_of(kHeartbeat1)},
    {kIdHeartbeatBase + 2, "HEARTBEAT_MC_R", FrameKind::Heartbeat, 2, "MC_R", kHeartbeat2,
     count_of(kHeartbeat2)},
    {kIdHeartbeatBase + 3, "HEARTBEAT_IMU", FrameKind::Heartbeat, 3, "IMU", kHeartbeat3,
     count_of(kHeartbeat3)},
    {kIdHeartbeatBase + 4, "HEARTBEAT_LOADCELL", FrameKind::Heartbeat, 4, "LOADCELL", kHeartbeat4,
     count_of(kHeartbeat4)},
    {kIdHeartbeatBase + 5, "HEARTBEAT_ONBOARD", FrameKind::Heartbeat, 5, "ONBOARD", kHeartbeat5,
     count_of(kHeartbeat5)},
};
constexpr int kFrameCount = static_cast<int>(sizeof(kFrames) / sizeof(kFrames[0]));
static_assert(kFrameCount <= 16, "per-id state arrays hold 16 ids");
constexpr int kMaxPayloadSignals = 6;

int frame_index(uint32_t id) {
  for (int i = 0; i < kFrameCount; ++i) {
    if (kFrames[i].id == id) return i;
  }
  return -1;
}

// Raw integer range a signal can hold, and the raw range its DBC [min|max] allows.
void raw_bounds(const SignalSpec& s, int64_t& lo, int64_t& hi) {
  int64_t rep_lo = 0, rep_hi = 0;
  if (s.is_signed) {
    rep_lo = -(int64_t{1} << (s.length - 1));
    rep_hi = (int64_t{1} << (s.length - 1)) - 1;
  } else {
    rep_hi = (int64_t{1} << s.length) - 1;
  }
  lo = std::llround((s.minimum - s.offset) / s.scale);
  hi = std::llround((s.maximum - s.offset) / s.scale);
  if (lo < rep_lo) lo = rep_lo;
  if (hi > rep_hi) hi = rep_hi;
}

int64_t raw_value(const uint8_t data[8], const SignalSpec& s) {
  uint64_t raw = extract_bits(data, s.start_bit, s.length);
  if (s.is_signed && s.length < 64 && (raw & (uint64_t{1} << (s.length - 1)))) {
    raw |= ~uint64_t{0} << s.length;  // sign-extend
  }
  return static_cast<int64_t>(raw);
}

}  // namespace

// ---- tables ------------------------------------------------------------------------------------
const FrameSpec* frame_specs(size_t* count) {
  if (count) *count = static_cast<size_t>(kFrameCount);
  return kFrames;
}
const FrameSpec* find_frame(uint32_t id) {
  const int i = frame_index(id);
  return i < 0 ? nullptr : &kFrames[i];
}

const char* reject_name(Reject reason) {
  switch (reason) {
    case Reject::None:
      return "none";
    case Reject::ErrorFrame:
      return "error_frame";
    case Reject::RemoteFrame:
      return "remote_frame";
    case Reject::ExtendedId:
      return "extended_id";
    case Reject::UnknownId:
      return "unknown_id";
    case Reject::BadDlc:
      return "bad_dlc";
    case Reject::BadChecksum:
      return "bad_checksum";
    case Reject::RepeatedCounter:
      return "repeated_counter";
    case Reject::OutOfRange:
      return "out_of_range";
    case Reject::kCount:
      break;
  }
  return "invalid";
}

// ---- bits and CRC ------------------------------------------------------------------------------
uint8_t crc8_j1850(const uint8_t* bytes, size_t len) {
  uint8_t crc = 0xFF;
  for (size_t i = 0; i < len; ++i) {
    crc ^= bytes[i];
    for (int b = 0; b < 8; ++b) {
      crc = (crc & 0x80) ? static_cast<uint8_t>((crc << 1) ^ 0x1D) : static_cast<uint8_t>(crc << 1);
    }
  }
  return static_cast<uint8_t>(crc ^ 0xFF);
}

uint8_t frame_checksum(uint32_t id, const uint8_t data[8]) {
  uint8_t buf[9];
  buf[0] = static_cast<uint8_t>(id & 0xFF);
  buf[1] = static_cast<uint8_t>((id >> 8) & 0xFF);
  std::memcpy(buf + 2, data, 7);
  return crc8_j1850(buf, sizeof buf);
}

uint64_t extract_bits(const uint8_t data[8], uint8_t start_bit, uint8_t length) {
  uint64_t word = 0;
  for (int i = 7; i >= 0; --i) word = (word << 8) | data[i];
  word >>= start_bit;
  if (length < 64) word &= (uint64_t{1} << length) - 1;
  return word;
}

void insert_bits(uint8_t data[8], uint8_t start_bit, uint8_t length, uint64_t raw) {
  uint64_t word = 0;
  for (int i = 7; i >= 0; --i) word = (word << 8) | data[i];
  const uint64_t mask = (length < 64 ? (uint64_t{1} << length) - 1 : ~uint64_t{0}) << start_bit;
  word = (word & ~mask) | ((raw << start_bit) & mask);
  for (int i = 0; i < 8; ++i) data[i] = static_cast<uint8_t>(word >> (8 * i));
}

// ---- encoder -----------------------------------------------------------------------------------
Encoder::Encoder() { reset(); }
void Encoder::reset() { std::memset(counters_, 0, sizeof counters_); }

uint8_t Encoder::next_counter(uint32_t id) const {
  const int i = frame_index(id);
  return i < 0 ? 0 : counters_[i];
}

bool Encoder::finish(const FrameSpec& spec, const double* values, CanFrame& out) {
  uint8_t data[8] = {};
  const int payload = spec.signal_count - 2;
  for (int i = 0; i < payload; ++i) {
    const SignalSpec& s = spec.signals[i];
    if (!std::isfinite(values[i])) return false;
    const double scaled = (values[i] - s.offset) / s.scale;
    if (!(std::fabs(scaled) < 9.0e18)) return false;
    const int64_t raw = std::llround(scaled);
    int64_t lo = 0, hi = 0;
    raw_bounds(s, lo, hi);
    if (raw < lo || raw > hi) return false;
    insert_bits(data, s.start_bit, s.length, static_cast<uint64_t>(raw));
  }
  const int idx = frame_index(spec.id);
  const uint8_t counter = counters_[idx];
  insert_bits(data, kCounterStartBit, kCounterLength, counter);
  data[7] = frame_checksum(spec.id, data);
  counters_[idx] = static_cast<uint8_t>((counter + 1) & 0x0F);
  out.id = spec.id;
  out.dlc = kFrameDlc;
  out.flags = 0;
  std::memcpy(out.data, data, 8);
  return true;
}

bool Encoder::encode(const MotorCommand& m, CanFrame& out) {
  const double v[] = {m.speed_target_rad_s[0], m.speed_target_rad_s[1], m.enable ? 1.0 : 0.0,
                      static_cast<double>(m.mode)};
  return finish(kFrames[frame_index(kIdMotorCmd)], v, out);
}
bool Encoder::encode(const MotorStatus1& m, CanFrame& out) {
  if (m.side != Side::Left && m.side != Side::Right) return false;
  const double v[] = {static_cast<double>(m.encoder_count), m.motor_speed_rad_s};
  return finish(kFrames[frame_index(kIdMcStatus1Left + static_cast<uint32_t>(m.side))], v, out);
}
bool Encoder::encode(const MotorStatus2& m, CanFrame& out) {
  if (m.side != Side::Left && m.side != Side::Right) return false;
  const double v[] = {m.current_a, m.pwm_duty, m.bus_voltage_v};
  return finish(kFrames[frame_index(kIdMcStatus2Left + static_cast<uint32_t>(m.side))], v, out);
}
bool Encoder::encode(const MotorStatus3& m, CanFrame& out) {
  if (m.side != Side::Left && m.side != Side::Right) return false;
  const double v[] = {m.temperature_c, static_cast<double>(m.faults), static_cast<double>(m.state)};
  return finish(kFrames[frame_index(kIdMcStatus3Left + static_cast<uint32_t>(m.side))], v, out);
}
bool Encoder::encode(const ImuAccel& m, CanFrame& out) {
  return finish(kFrames[frame_index(kIdImuAccel)], m.accel_m_s2, out);
}
bool Encoder::encode(const ImuGyro& m, CanFrame& out) {
  return finish(kFrames[frame_index(kIdImuGyro)], m.gyro_rad_s, out);
}
bool Encoder::encode(const LoadCell& m, CanFrame& out) {
  const double v[] = {m.axle_force_x_n, m.axle_force_z_n, m.drive_torque_nm};
  return finish(kFrames[frame_index(kIdLoadCell)], v, out);
}
bool Encoder::encode(const Heartbeat& m, CanFrame& out) {
  if (m.node_id < 1 || m.node_id > kNodeIdMax) return false;
  const double v[] = {static_cast<double>(m.node_id), static_cast<double>(m.node_state),
                      static_cast<double>(m.uptime_s)};
  return finish(kFrames[frame_index(kIdHeartbeatBase + m.node_id)], v, out);
}

// ---- decoder -----------------------------------------------------------------------------------
Decoder::Decoder() { reset(); }
void Decoder::reset() {
  std::memset(rejected_, 0, sizeof rejected_);
  accepted_ = 0;
  lost_frames_ = 0;
  std::memset(last_counter_, 0, sizeof last_counter_);
  std::memset(seen_, 0, sizeof seen_);
}

uint64_t Decoder::rejected(Reject reason) const {
  if (reason == Reject::None) return accepted_;
  const size_t i = static_cast<size_t>(reason);
  return i < kRejectCount ? rejected_[i] : 0;
}
uint64_t Decoder::rejected_total() const {
  uint64_t sum = 0;
  for (size_t i = 1; i < kRejectCount; ++i) sum += rejected_[i];
  return sum;
}
Reject Decoder::reject(Reject reason) {
  ++rejected_[static_cast<size_t>(reason)];
  return reason;
}

Reject Decoder::decode(const CanFrame& in, DecodedFrame& out) {
  if (in.flags & CanFrame::kFlagError) return reject(Reject::ErrorFrame);
  if (in.flags & CanFrame::kFlagRemote) return reject(Reject::RemoteFrame);
  if (in.flags & CanFrame::kFlagExtended) return reject(Reject::ExtendedId);
  const int idx = frame_index(in.id);
  if (idx < 0) return reject(Reject::UnknownId);
  if (in.dlc != kFrameDlc) return reject(Reject::BadDlc);
  if (frame_checksum(in.id, in.data) != in.data[7]) return reject(Reject::BadChecksum);
  const uint8_t counter =
      static_cast<uint8_t>(extract_bits(in.data, kCounterStartBit, kCounterLength));
  uint64_t gap = 0;
  if (seen_[idx]) {
    if (counter == last_counter_[idx]) return reject(Reject::RepeatedCounter);
    gap = static_cast<uint64_t>((counter - last_counter_[idx] - 1) & 0x0F);
  }
  // Authentic frame (CRC ok, new counter): advance the sequence even if a value is out of range.
  seen_[idx] = true;
  last_counter_[idx] = counter;
  lost_frames_ += gap;

  const FrameSpec& spec = kFrames[idx];
  double v[kMaxPayloadSignals];
  const int payload = spec.signal_count - 2;
  for (int i = 0; i < payload; ++i) {
    const SignalSpec& s = spec.signals[i];
    const int64_t raw = raw_value(in.data, s);
    int64_t lo = 0, hi = 0;
    raw_bounds(s, lo, hi);
    if (raw < lo || raw > hi) return reject(Reject::OutOfRange);
    v[i] = static_cast<double>(raw) * s.scale + s.offset;
  }

  out.kind = spec.kind;
  out.id = in.id;
  out.counter = counter;
  out.timestamp_us = in.timestamp_us;
  switch (spec.kind) {
    case FrameKind::MotorCommand:
      out.motor_command.speed_target_rad_s[0] = v[0];
      out.motor_command.speed_target_rad_s[1] = v[1];
      out.motor_command.enable = v[2] != 0.0;
      out.motor_command.mode = static_cast<uint8_t>(v[3]);
      break;
    case FrameKind::MotorStatus1:
      out.status1.side = static_cast<Side>(spec.index);
      out.status1.encoder_count = static_cast<int32_t>(raw_value(in.data, spec.signals[0]));
      out.status1.motor_speed_rad_s = v[1];
      break;
    case FrameKind::MotorStatus2:
      out.status2.side = static_cast<Side>(spec.index);
      out.status2.current_a = v[0];
      out.status2.pwm_duty = v[1];
      out.status2.bus_voltage_v = v[2];
      break;
    case FrameKind::MotorStatus3:
      out.status3.side = static_cast<Side>(spec.index);
      out.status3.temperature_c = v[0];
      out.status3.faults = static_cast<uint8_t>(v[1]);
      out.status3.state = static_cast<uint8_t>(v[2]);
      break;
    case FrameKind::ImuAccel:
      for (int i = 0; i < 3; ++i) out.accel.accel_m_s2[i] = v[i];
      break;
    case FrameKind::ImuGyro:
      for (int i = 0; i < 3; ++i) out.gyro.gyro_rad_s[i] = v[i];
      break;
    case FrameKind::LoadCell:
      out.load_cell.axle_force_x_n = v[0];
      out.load_cell.axle_force_z_n = v[1];
      out.load_cell.drive_torque_nm = v[2];
      break;
    case FrameKind::Heartbeat:
      out.heartbeat.node_id = static_cast<uint8_t>(v[0]);
      out.heartbeat.node_state = static_cast<uint8_t>(v[1]);
      out.heartbeat.uptime_s = static_cast<uint32_t>(raw_value(in.data, spec.signals[2]));
      break;
  }
  ++accepted_;
  return Reject::None;
}

}  // namespace polibot::can
