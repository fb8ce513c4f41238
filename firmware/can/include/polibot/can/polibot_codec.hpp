#pragma once
// Codec for the Polibot CAN protocol (firmware/can/polibot.dbc is the source of truth; the
// CONVENTIONS.md frame table summarises it). Physical units in, CanFrame out, and back.
//
// Every frame: 11-bit id, DLC 8, Intel (little-endian) signals, byte 6 bits 4..7 = 4-bit rolling
// counter (one per id, +1 per frame, wraps 15->0), byte 7 = CRC-8 SAE J1850 (poly 0x1D, init 0xFF,
// xorout 0xFF) over [id low byte, id high byte, data0..data6].
//
// Firmware-grade: no heap, no exceptions, no RTTI (built with -fno-exceptions -fno-rtti), no
// std::string. The same code runs in the microcontroller firmware, the simulator and onboard.
// The signal tables (signal_specs()/frame_specs()) drive packing and unpacking, and a test checks
// them against the DBC with cantools, so code and DBC cannot drift apart.
#include <cstddef>
#include <cstdint>

#include "polibot/can/can_frame.hpp"

namespace polibot::can {

// ---- ids ---------------------------------------------------------------------------------------
constexpr uint32_t kIdMotorCmd = 0x100;
constexpr uint32_t kIdMcStatus1Left = 0x110;  // +1 for Right
constexpr uint32_t kIdMcStatus2Left = 0x120;  // +1 for Right
constexpr uint32_t kIdMcStatus3Left = 0x130;  // +1 for Right
constexpr uint32_t kIdImuAccel = 0x140;
constexpr uint32_t kIdImuGyro = 0x141;
constexpr uint32_t kIdLoadCell = 0x150;
constexpr uint32_t kIdHeartbeatBase = 0x700;  // HEARTBEAT id = 0x700 + node id

// Node ids (HEARTBEAT NodeId / id offset).
constexpr uint8_t kNodeMcLeft = 1;
constexpr uint8_t kNodeMcRight = 2;
constexpr uint8_t kNodeImu = 3;
constexpr uint8_t kNodeLoadCell = 4;
constexpr uint8_t kNodeOnboard = 5;
constexpr uint8_t kNodeIdMax = 5;

constexpr uint8_t kFrameDlc = 8;

// ---- value tables (DBC VAL_) -------------------------------------------------------------------
enum class Side : uint8_t { Left = 0, Right = 1 };

constexpr uint8_t kModeSpeed = 0;  // MOTOR_CMD Mode: track the speed targets
constexpr uint8_t kModeStop = 1;   // MOTOR_CMD Mode: controlled stop (speed target 0)

constexpr uint8_t kStateDisabled = 0;  // MC_x_STATUS3 State
constexpr uint8_t kStateEnabled = 1;
constexpr uint8_t kStateFault = 2;

constexpr uint8_t kFaultOvercurrent = 1u << 0;  // MC_x_STATUS3 Faults bits
constexpr uint8_t kFaultOvertemperature = 1u << 1;
constexpr uint8_t kFaultUndervoltage = 1u << 2;
constexpr uint8_t kFaultCommandWatchdog = 1u << 3;
constexpr uint8_t kFaultEncoder = 1u << 4;

constexpr uint8_t kNodeStateBoot = 0;  // HEARTBEAT NodeState
constexpr uint8_t kNodeStateOperational = 1;
constexpr uint8_t kNodeStateError = 2;

// ---- physical messages -------------------------------------------------------------------------
// Ranges: see signal_specs() / the DBC [min|max]; encode() refuses values outside them.
struct MotorCommand {
  double speed_target_rad_s[2];  // sprocket speed targets, rad/s, index = Side (0 Left, 1 Right)
  bool enable;                   // false: motors unpowered (duty 0)
  uint8_t mode;                  // kModeSpeed / kModeStop
};
struct MotorStatus1 {
  Side side;
  int32_t encoder_count;     // quadrature counts on the motor shaft (4 x 1024 per motor rev)
  double motor_speed_rad_s;  // motor-shaft speed, rad/s (= 30 x sprocket speed)
};
struct MotorStatus2 {
  Side side;
  double current_a;      // motor current, A (signed: negative when regenerating)
  double pwm_duty;       // applied PWM duty, -1..1
  double bus_voltage_v;  // supply bus voltage, V
};
struct MotorStatus3 {
  Side side;
  double temperature_c;  // motor/driver temperature, degC (1 degC resolution)
  uint8_t faults;        // kFault* bits
  uint8_t state;         // kState*
};
struct ImuAccel {
  double accel_m_s2[3];  // body-frame specific force incl. gravity, m/s^2, x y z
};
struct ImuGyro {
  double gyro_rad_s[3];  // body-frame angular rate, rad/s, x y z
};
struct LoadCell {
  double axle_force_x_n;   // front-left road wheel W3 axle force, longitudinal, N
  double axle_force_z_n;   // front-left road wheel W3 axle force, vertical, N
  double drive_torque_nm;  // left sprocket shaft drive torque Td, N*m
};
struct Heartbeat {
  uint8_t node_id;     // 1..5 (kNode*); the frame id is 0x700 + node_id
  uint8_t node_state;  // kNodeState*
  uint32_t uptime_s;   // seconds since the node booted
};

enum class FrameKind : uint8_t {
  MotorCommand,
  MotorStatus1,
  MotorStatus2,
  MotorStatus3,
  ImuAccel,
  ImuGyro,
  LoadCell,
  Heartbeat
};

// Result of Decoder::decode(). Only the member that matches `kind` is valid.
struct DecodedFrame {
  FrameKind kind;
  uint32_t id;
  uint8_t counter;       // the frame's rolling counter 0..15
  int64_t timestamp_us;  // copied from the CanFrame
  MotorCommand motor_command;
  MotorStatus1 status1;
  MotorStatus2 status2;
  MotorStatus3 status3;
  ImuAccel accel;
  ImuGyro gyro;
  LoadCell load_cell;
  Heartbeat heartbeat;
};

// Why a frame was rejected, in the order the checks run.
enum class Reject : uint8_t {
  None,             // accepted
  ErrorFrame,       // CanFrame::kFlagError
  RemoteFrame,      // CanFrame::kFlagRemote (RTR)
  ExtendedId,       // CanFrame::kFlagExtended (the protocol uses 11-bit ids only)
  UnknownId,        // id not in the DBC
  BadDlc,           // dlc != 8
  BadChecksum,      // CRC-8 mismatch
  RepeatedCounter,  // same rolling counter as the previous accepted frame of that id
  OutOfRange,       // a decoded value outside the DBC [min|max] (or NodeId != id - 0x700)
  kCount
};
constexpr size_t kRejectCount = static_cast<size_t>(Reject::kCount);
// Static name ("none", "error_frame", "remote_frame", "extended_id", "unknown_id", "bad_dlc",
// "bad_checksum", "repeated_counter", "out_of_range"); "invalid" for anything else.
const char* reject_name(Reject reason);

// ---- tables (the DBC in C++) -------------------------------------------------------------------
struct SignalSpec {
  const char* name;   // DBC signal name
  uint8_t start_bit;  // Intel start bit (LSB position)
  uint8_t length;     // bits
  bool is_signed;     // two's complement
  double scale;       // physical = raw * scale + offset
  double offset;
  double minimum;  // DBC [min|max], physical
  double maximum;
  const char* unit;  // DBC unit string ("" for none)
};
struct FrameSpec {
  uint32_t id;
  const char* name;  // DBC message name, e.g. "MC_L_STATUS1", "HEARTBEAT_IMU"
  FrameKind kind;
  uint8_t index;              // Side for motor-controller frames, node id for heartbeats, else 0
  const char* sender;         // DBC transmitter node
  const SignalSpec* signals;  // payload signals, in DBC order, then Counter and Checksum
  uint8_t signal_count;
};
// Every frame of the protocol (15: MOTOR_CMD, 3x2 motor-controller status, IMU_ACCEL, IMU_GYRO,
// LOADCELL, 5 heartbeats). Static storage; count written to *count.
const FrameSpec* frame_specs(size_t* count);
// The frame spec for an 11-bit id, nullptr if the id is not in the protocol.
const FrameSpec* find_frame(uint32_t id);
// Counter and Checksum signals, shared by every frame.
constexpr uint8_t kCounterStartBit = 52, kCounterLength = 4;
constexpr uint8_t kChecksumStartBit = 56, kChecksumLength = 8;

// Physical limits (the DBC [min|max]) that firmware clamps to before encoding.
namespace limits {
constexpr double kSpeedTargetRadS = 20.0;   // |MOTOR_CMD SpeedTarget*|, sprocket rad/s
constexpr double kMotorSpeedRadS = 1000.0;  // |MotorSpeed|, motor shaft rad/s
constexpr double kCurrentA = 100.0;         // |Current|
constexpr double kPwmDuty = 1.0;            // |PwmDuty|
constexpr double kBusVoltageMaxV = 60.0;    // BusVoltage 0..60 V
constexpr double kTemperatureMinC = -40.0;  // Temperature -40..200 degC
constexpr double kTemperatureMaxC = 200.0;
constexpr uint8_t kFaultsMax = 31;  // bits 5..7 reserved
constexpr uint8_t kStateMax = 2;
constexpr uint8_t kModeMax = 1;
constexpr uint8_t kNodeStateMax = 2;
constexpr double kAccelM_S2 = 32.767;      // |Accel*| (raw int16 limit x 0.001)
constexpr double kGyroRadS = 3.2767;       // |Gyro*| (raw int16 limit x 0.0001)
constexpr double kAxleForceN = 3276.7;     // |AxleForce*| (raw int16 limit x 0.1)
constexpr double kDriveTorqueNm = 327.67;  // |DriveTorque| (raw int16 limit x 0.01)
}  // namespace limits

// CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xorout 0xFF) of `len` bytes.
uint8_t crc8_j1850(const uint8_t* bytes, size_t len);
// The protocol checksum of a frame: CRC over [id & 0xFF, (id >> 8) & 0xFF, data[0..6]].
uint8_t frame_checksum(uint32_t id, const uint8_t data[8]);

// Raw bit access (Intel byte order), exposed for tests and tools.
uint64_t extract_bits(const uint8_t data[8], uint8_t start_bit, uint8_t length);
void insert_bits(uint8_t data[8], uint8_t start_bit, uint8_t length, uint64_t raw);

// ---- encoder -----------------------------------------------------------------------------------
// Produces frames with a rolling counter per id (starting at 0) and the checksum. encode() returns
// false and leaves `out` and the counter untouched when a value is non-finite or outside the DBC
// range (after rounding to the signal resolution, so a value within half an LSB of a limit
// passes), or the heartbeat node id is not 1..5. `out.timestamp_us` is not touched: the caller
// stamps the frame. Side comes from the struct (MotorStatus*), the heartbeat id from node_id.
class Encoder {
 public:
  Encoder();
  bool encode(const MotorCommand& msg, CanFrame& out);
  bool encode(const MotorStatus1& msg, CanFrame& out);
  bool encode(const MotorStatus2& msg, CanFrame& out);
  bool encode(const MotorStatus3& msg, CanFrame& out);
  bool encode(const ImuAccel& msg, CanFrame& out);
  bool encode(const ImuGyro& msg, CanFrame& out);
  bool encode(const LoadCell& msg, CanFrame& out);
  bool encode(const Heartbeat& msg, CanFrame& out);
  // Next counter value that frames of `id` will carry (0..15); 0 for unknown ids.
  uint8_t next_counter(uint32_t id) const;
  void reset();

 private:
  bool finish(const FrameSpec& spec, const double* values, CanFrame& out);
  uint8_t counters_[16];
};

// ---- decoder -----------------------------------------------------------------------------------
// Validates and decodes frames, counting each rejection by reason. Checks run in the order of
// Reject. Counter tracking per id: the first frame of an id is accepted as is; a counter equal to
// the previous one is RepeatedCounter (duplicate or stale frame, rejected); a jump > 1 is accepted
// and the missing frames are added to lost_frames(). A frame rejected as OutOfRange had a valid
// checksum, so it still advances that id's counter (no false gap afterwards).
class Decoder {
 public:
  Decoder();
  // Fills `out` (only when Reject::None) and returns the verdict.
  Reject decode(const CanFrame& in, DecodedFrame& out);
  uint64_t rejected(Reject reason) const;  // frames rejected for `reason` (None -> accepted())
  uint64_t rejected_total() const;
  uint64_t accepted() const { return accepted_; }
  uint64_t lost_frames() const { return lost_frames_; }  // sum of counter gaps
  void reset();

 private:
  Reject reject(Reject reason);
  uint64_t rejected_[kRejectCount];
  uint64_t accepted_ = 0;
  uint64_t lost_frames_ = 0;
  uint8_t last_counter_[16];
  bool seen_[16];
};

}  // namespace polibot::can
