#pragma once
// One simulated Polibot with its firmware in the loop. The simulation exchanges ONLY CAN frames
// with the onboard stack: sensor/status frames out (motor controllers, IMU node, load-cell node,
// each at its own rate, packed by the project codec), MOTOR_CMD frames in (receive_can(), or the
// scenario's scripted profile, which is encoded as MOTOR_CMD frames by a built-in command node and
// goes through the same path). LCM messages (clock, ground truth, noisy pose, perceived terrain
// patch, health) go to a polibot::core::MessageSink.
//
//   Simulation sim(scenario, params);
//   while (!sim.done()) sim.step(&can_sink, &lcm_sink);     // one physics step
//
// Deterministic: the same scenario, params, seed and received frames give bit-identical frames
// and messages (single-threaded Bullet world rebuilt per Simulation, fixed step, seeded noise).
// Construction allocates and throws (ParamError / runtime_error naming the key or file);
// step() does not allocate and does not throw.
#include <cstdint>
#include <memory>
#include <random>

#include "polibot/can/can_frame.hpp"
#include "polibot/can/polibot_codec.hpp"
#include "polibot/core/node.hpp"
#include "polibot/firmware/motor_controller.hpp"
#include "polibot/firmware/sensor_node.hpp"
#include "polibot/sim/scenario.hpp"
#include "polibot/sim/terrain.hpp"
#include "polibot/sim/vehicle.hpp"

namespace polibot {
class pose_t;  // LCM type (lcmtypes/)
}

namespace polibot::sim {

// One sample of the validation signals (hull CoG, world frame), recorded every physics step.
struct RideSample {
  double t_s;
  double x_a_m;             // vehicle reference point A, x
  double cog_vz_m_s;        // vertical velocity of the CoG
  double cog_vx_m_s;        // forward velocity (along the initial heading)
  double pitch_rate_rad_s;  // body y rate
};

// What the simulator gives the onboard stack as localisation (set_pose_output). Default: the noisy
// POLIBOT_POSE of a localisation source, no fixes. The rover stack sets publish_pose = false (the
// onboard estimator publishes POLIBOT_POSE) and may ask for absolute fixes on POLIBOT_POSE_FIX
// (pose_fix_t: truth + Gaussian noise from a separate seeded generator, so the sensor noise does
// not depend on these options). The truth stays on POLIBOT_SIM_TRUTH either way, at truth_rate_hz.
struct PoseOutput {
  bool publish_pose = true;
  double fix_rate_hz = 0.0;        // 0: no fixes
  double fix_noise_m = 0.5;        // 1-sigma per axis
  double fix_yaw_noise_rad = 0.0;  // > 0: the fix carries yaw with this 1-sigma
  double fix_until_s = -1.0;       // >= 0: no fixes after this simulated time
  // POLIBOT_SIM_TRUTH rate, Hz; 0: every sensor tick (sensors.rate_hz). Scoring (metres on sand,
  // drift, slip RMSE) needs far less than the sensors' 100 Hz; a live demo logs it at 20 Hz.
  double truth_rate_hz = 0.0;
};

// A CAN node of the simulated rover (the firmware nodes whose frames the simulator sends).
enum class CanNode { kMotorLeft, kMotorRight, kImu, kLoadCell, kCount };
// "motor_left" | "motor_right" | "imu" | "loadcell" -> node; false if the name is none of these.
bool parse_can_node(const char* name, CanNode& out);

// A fault of the bus wiring (issue 16): the node's firmware keeps running, but none of its frames
// (data and heartbeat) reach the bus in [from_us, until_us) of simulated time, as with a
// disconnected transceiver. Counted by frames_silenced().
struct CanSilence {
  CanNode node = CanNode::kImu;
  int64_t from_us = 0, until_us = 0;
};

class Simulation {
 public:
  Simulation(const Scenario& scenario, const SimParams& params);
  ~Simulation();

  // A CAN frame from the bus (MOTOR_CMD is used, everything else is ignored by the firmware).
  void receive_can(const can::CanFrame& frame);
  // One physics step. Frames the firmware sends go to `can` and LCM messages to `lcm` (either
  // may be null). Returns the number of CAN frames emitted.
  int step(core::CanSink* can, core::MessageSink* lcm);
  bool done() const { return now_us_ >= duration_us_; }
  int64_t now_us() const { return now_us_; }
  int64_t step_us() const { return dt_us_; }
  // Wall-clock real-time factor for the clock message (set by the process), -.
  void set_realtime_factor(double rtf) { realtime_factor_ = rtf; }
  void set_pose_output(const PoseOutput& o);
  // Silences one CAN node for a while (at most one window; a later call replaces it).
  void set_can_silence(const CanSilence& s) { silence_ = s; }
  uint64_t frames_silenced() const { return frames_silenced_; }

  const Vehicle& vehicle() const { return *vehicle_; }
  const Terrain& terrain() const { return *terrain_; }
  const Scenario& scenario() const { return scenario_; }
  const firmware::MotorController& motor_controller(int side) const { return *mc_[side]; }
  // Latest ride sample (updated every step).
  const RideSample& ride() const { return ride_; }
  uint64_t frames_sent() const { return frames_sent_; }
  uint64_t commands_received() const { return commands_received_; }
  // Terrain patches published so far: full (keyframes, POLIBOT_TERRAIN_PATCH) and deltas
  // (POLIBOT_TERRAIN_PATCH_DELTA), SimParams::patch_keyframe_s.
  int64_t patch_keyframes() const;
  int64_t patch_deltas() const;
  // Rows of the 2 Hz terrain patch sampled per step. 0 (the default, and lockstep's): the whole
  // patch in the step it comes due. A few rows (realtime) spread its 160 x 160 terrain samples
  // (~0.6 ms, alone over a 125 us step budget at 8x) over tens of steps. Either way the patch
  // keeps the pose and the stamp of the step it came due and its cells get the same bits; only
  // the step it is published in differs. Precondition: rows >= 0.
  void set_patch_rows_per_step(int rows) { patch_rows_per_step_ = rows; }
  // Patches that came due while the previous one was still being sampled (that one was then
  // finished in one step).
  int64_t patch_catchups() const { return patch_catchups_; }
  // Health report fields for the process.
  int64_t steps() const { return steps_; }
  // Step-timing statistics the process measured (published on the next POLIBOT_HEALTH).
  void set_timing(int32_t p50_us, int32_t p99_us, int32_t max_us, int64_t overruns, double cpu_s,
                  int64_t max_rss_kb);

 private:
  void scripted_command(core::CanSink* can);
  void impose_drive();
  bool script_set_point(double t, double& v, double& w) const;
  void sprocket_speeds(double v, double w, double out[2]) const;
  void sense(core::CanSink* can, core::MessageSink* lcm);
  void publish_lcm(core::MessageSink* lcm);
  void publish_pose(core::MessageSink* lcm, const polibot::pose_t& truth);
  void publish_patch(core::MessageSink* lcm, const polibot::pose_t& truth);
  void advance_patch(core::MessageSink* lcm, bool sensor_tick);
  void sample_patch_rows(int rows);
  void encode_patch(int rows);
  void send_patch(core::MessageSink* lcm);
  void finish_patch(core::MessageSink* lcm);
  int flush_tx(core::CanSink* can);

  Scenario scenario_;
  SimParams params_;
  std::unique_ptr<Terrain> terrain_;
  VehicleGeometry geometry_;
  std::unique_ptr<Vehicle> vehicle_;
  std::unique_ptr<firmware::MotorController> mc_[2];
  std::unique_ptr<firmware::ImuNode> imu_;
  std::unique_ptr<firmware::LoadCellNode> load_cell_;
  can::Encoder command_encoder_;  // the scripted command source ("onboard" node)
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  PoseOutput pose_output_;
  std::mt19937_64 fix_rng_;  // fixes only (seed + 1): sensor noise is independent of the fixes
  int64_t next_fix_us_ = 0;
  int64_t next_truth_us_ = 0;
  // sensor biases
  double accel_bias_[3] = {}, gyro_bias_[3] = {}, current_bias_[2] = {};
  double force_bias_[2] = {}, torque_bias_ = 0.0;
  double pose_offset_[3] = {};  // slowly varying localisation error (random walk)
  // state
  int64_t now_us_ = 0;
  int64_t dt_us_ = 1000;
  int64_t duration_us_ = 0;
  int64_t settle_us_ = 0;
  int64_t sensor_period_us_ = 10000;
  int64_t next_sensor_us_ = 0;
  int64_t next_pose_us_ = 0;
  int64_t next_patch_us_ = 0;
  // A patch spread over steps (patch_rows_per_step_ > 0) goes through its phases one step at a
  // time: the rows, then the keyframe / delta encoding, then the send; its first grid index
  // (k0x, k0y) and stamp are those of the step it came due.
  enum class PatchPhase { kIdle, kSampling, kEncode, kSend };
  PatchPhase patch_phase_ = PatchPhase::kIdle;
  int patch_rows_per_step_ = 0;
  int patch_row_next_ = 0;
  double patch_k0x_ = 0.0, patch_k0y_ = 0.0;
  int64_t patch_utime_ = 0;
  int64_t patch_catchups_ = 0;
  int64_t next_health_us_ = 0;
  int64_t next_command_us_ = 0;
  double duty_[2] = {};
  double script_v_ = 0.0;   // ramped scripted speed, m/s
  double imposed_v_ = 0.0;  // ramped speed of the imposed drive, m/s
  double bus_voltage_v_ = 24.0;
  double temperature_c_[2] = {};
  double prev_imu_vel_[3] = {};
  bool have_prev_ = false;
  bool locked_applied_ = false;
  double distance_m_ = 0.0;
  double last_pos_[2] = {};
  double heading0_[2] = {1.0, 0.0};
  double realtime_factor_ = 0.0;
  RideSample ride_{};
  uint64_t frames_sent_ = 0;
  CanSilence silence_{CanNode::kImu, 0, 0};
  uint64_t frames_silenced_ = 0;
  uint64_t commands_received_ = 0;
  int64_t steps_ = 0;
  static constexpr int kTxMax = 32;
  can::CanFrame tx_[kTxMax];
  struct LcmBuffers;
  std::unique_ptr<LcmBuffers> lcm_;
};

}  // namespace polibot::sim
