#include "polibot/sim/simulation.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "polibot/clock_t.hpp"
#include "polibot/health_t.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/msgs/terrain_patch.hpp"
#include "polibot/pose_fix_t.hpp"
#include "polibot/pose_t.hpp"
#include "polibot/sim_ground_truth_t.hpp"

namespace polibot::sim {

struct Simulation::LcmBuffers {
  polibot::clock_t clock{};
  polibot::sim_ground_truth_t truth{};
  polibot::pose_t pose{};
  polibot::pose_fix_t fix{};
  msgs::TerrainPatchWriter patch;  // 100 kB, allocated once
  // Keyframe or delta for each patch (SimParams::patch_keyframe_s); set in the constructor.
  std::unique_ptr<msgs::TerrainPatchDeltaEncoder> patch_stream;
  int patch_cells = 0;
  double patch_res = 0.25;
  polibot::health_t health{};
};

namespace {
// Body-to-world rotation from a w,x,y,z quaternion, applied transposed (world -> body).
void world_to_body(const double q[4], const double v[3], double out[3]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double R[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  for (int i = 0; i < 3; ++i) out[i] = R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2];
}
}  // namespace

Simulation::Simulation(const Scenario& scenario, const SimParams& params)
    : scenario_(scenario),
      params_(params),
      rng_(scenario.seed),
      fix_rng_(scenario.seed + 1),
      lcm_(std::make_unique<LcmBuffers>()) {
  if (scenario_.locked && params_.vehicle.locked_belt_fixed_loop) {  // vehicle.hpp
    params_.vehicle.span_taut_string = true;
    params_.vehicle.belt_envelope_slope = 0.0;
  }
  {
    core::ParamReader root = core::ParamReader::from_file(scenario_.source);
    core::ParamReader tr = root.child("terrain");
    terrain_ = std::make_unique<Terrain>(
        Terrain::from_params(tr, params_.materials, scenario_.seed, params_.vehicle.belt_bridge_m,
                             params_.vehicle.belt_envelope_slope,
                             params_.vehicle.belt_wrap_from_load ? kBeltWrapLevels : 0));
    tr.finish();
  }
  if (scenario_.start_from_terrain) {
    if (!terrain_->has_start())
      throw core::ParamError(scenario_.source +
                             ": start.from_terrain: the terrain offers no start pose");
    scenario_.start.x = terrain_->start()[0];
    scenario_.start.y = terrain_->start()[1];
    scenario_.start.yaw = terrain_->start()[2];
  }
  geometry_ = load_vehicle_geometry(scenario_.geometry_path);
  params_.vehicle.gravity_m_s2 = scenario_.gravity_m_s2;
  vehicle_ = std::make_unique<Vehicle>(params_.vehicle, geometry_, *terrain_, scenario_.start);
  for (int s = 0; s < 2; ++s) {
    firmware::MotorControllerConfig cfg;
    cfg.side = s == 0 ? can::Side::Left : can::Side::Right;
    cfg.node_id = s == 0 ? can::kNodeMcLeft : can::kNodeMcRight;
    cfg.gear_ratio = params_.vehicle.motor.gear_ratio;
    cfg.watchdog_timeout_us = static_cast<int64_t>(params_.watchdog_timeout_s * 1e6);
    cfg.status12_period_us = static_cast<int64_t>(1e6 / params_.sensor_rate_hz);
    mc_[s] = std::make_unique<firmware::MotorController>(cfg);
  }
  firmware::SensorNodeConfig ncfg;
  ncfg.sample_period_us = static_cast<int64_t>(1e6 / params_.sensor_rate_hz);
  imu_ = std::make_unique<firmware::ImuNode>(ncfg);
  load_cell_ = std::make_unique<firmware::LoadCellNode>(ncfg);
  dt_us_ = static_cast<int64_t>(std::llround(scenario_.physics_dt_s * 1e6));
  duration_us_ = static_cast<int64_t>(std::llround(scenario_.duration_s * 1e6));
  settle_us_ = static_cast<int64_t>(std::llround(scenario_.settle_s * 1e6));
  sensor_period_us_ = ncfg.sample_period_us;
  const SensorNoise& n = params_.noise;
  for (int i = 0; i < 3; ++i) accel_bias_[i] = n.accel_bias_m_s2 * normal_(rng_);
  for (int i = 0; i < 3; ++i) gyro_bias_[i] = n.gyro_bias_rad_s * normal_(rng_);
  for (int i = 0; i < 2; ++i) current_bias_[i] = n.current_bias_a * normal_(rng_);
  for (int i = 0; i < 2; ++i) force_bias_[i] = n.force_bias_n * normal_(rng_);
  torque_bias_ = n.torque_bias_nm * normal_(rng_);
  for (double& t : temperature_c_) t = params_.ambient_temperature_c;
  bus_voltage_v_ = params_.battery_voltage_v;
  heading0_[0] = std::cos(scenario_.start.yaw);
  heading0_[1] = std::sin(scenario_.start.yaw);
  double a[3];
  vehicle_->hull_position(a);
  last_pos_[0] = a[0];
  last_pos_[1] = a[1];
  next_command_us_ = settle_us_;

  // LCM messages: sizes and strings fixed here so publishing never allocates.
  LcmBuffers& L = *lcm_;
  L.health.process = "sim";
  L.health.pid = static_cast<int32_t>(getpid());
  L.health.detail = "running";
  L.health.period_us = dt_us_;
  const char* names[] = {"can_frames_sent", "motor_commands_received", "mc_left_faults",
                         "mc_right_faults", "imu_sample_errors",       "loadcell_sample_errors"};
  L.health.n_counters = 6;
  L.health.counter_names.assign(std::begin(names), std::end(names));
  L.health.counter_values.assign(6, 0);
  const double res = terrain_->patch_resolution_m();
  const int cells = std::min(
      msgs::kPatchMaxCells, std::max(1, static_cast<int>(std::lround(params_.patch_size_m / res))));
  L.patch.reset(cells, cells, res);
  L.patch_cells = cells;
  L.patch_res = res;
  L.patch_stream = std::make_unique<msgs::TerrainPatchDeltaEncoder>(
      static_cast<int64_t>(std::llround(params_.patch_keyframe_s * 1e6)),
      static_cast<int64_t>(std::llround(params_.patch_keyframe_startup_s * 1e6)));
}

Simulation::~Simulation() = default;

int64_t Simulation::patch_keyframes() const { return lcm_->patch_stream->keyframes(); }
int64_t Simulation::patch_deltas() const { return lcm_->patch_stream->deltas(); }

bool parse_can_node(const char* name, CanNode& out) {
  static const char* const kNames[] = {"motor_left", "motor_right", "imu", "loadcell"};
  for (int i = 0; i < static_cast<int>(CanNode::kCount); ++i)
    if (std::strcmp(name, kNames[i]) == 0) {
      out = static_cast<CanNode>(i);
      return true;
    }
  return false;
}

void Simulation::set_timing(int32_t p50_us, int32_t p99_us, int32_t max_us, int64_t overruns,
                            double cpu_s, int64_t max_rss_kb) {
  polibot::health_t& h = lcm_->health;
  h.latency_p50_us = p50_us;
  h.latency_p99_us = p99_us;
  h.latency_max_us = max_us;
  h.overruns = overruns;
  h.cpu_s = cpu_s;
  h.max_rss_kb = max_rss_kb;
}

void Simulation::receive_can(const can::CanFrame& frame) {
  if (frame.id == can::kIdMotorCmd) ++commands_received_;
  for (auto& mc : mc_) mc->on_can(frame);
}

// The script's set point at t (s after settling): the last segment started at or before t;
// false (no set point) before the first one.
bool Simulation::script_set_point(double t, double& v, double& w) const {
  const CommandProfile& cp = scenario_.commands;
  int k = -1;
  for (size_t i = 0; i < cp.t_s.size(); ++i)
    if (cp.t_s[i] <= t) k = static_cast<int>(i);
  v = k >= 0 ? cp.v_m_s[k] : 0.0;
  w = k >= 0 ? cp.yaw_rate_rad_s[k] : 0.0;
  return k >= 0;
}

// Sprocket speeds (left, right), rad/s, of a skid-steer motion at v (m/s) and yaw rate w (rad/s).
void Simulation::sprocket_speeds(double v, double w, double out[2]) const {
  const double half_b = 0.5 * geometry_.track_gauge_m, rs = params_.vehicle.sprocket_radius_m;
  out[0] = (v - w * half_b) / rs;
  out[1] = (v + w * half_b) / rs;
}

void Simulation::scripted_command(core::CanSink* can) {
  const CommandProfile& cp = scenario_.commands;
  if (!cp.scripted || now_us_ < next_command_us_) return;
  next_command_us_ += static_cast<int64_t>(std::llround(cp.period_s * 1e6));
  const double t = (now_us_ - settle_us_) * 1e-6;
  if (t >= cp.end_s) return;
  double v_target, w;
  script_set_point(t, v_target, w);
  const double dv = cp.accel_limit_m_s2 * cp.period_s;
  script_v_ += std::clamp(v_target - script_v_, -dv, dv);
  can::MotorCommand cmd{};
  sprocket_speeds(script_v_, w, cmd.speed_target_rad_s);
  cmd.enable = true;
  cmd.mode = can::kModeSpeed;
  can::CanFrame f;
  if (!command_encoder_.encode(cmd, f)) return;
  f.timestamp_us = now_us_;
  // The scripted command goes on the bus like the planner's would, and into the firmware.
  if (can) can->send(f);
  ++frames_sent_;
  receive_can(f);
}

// The imposed drive (Scenario::imposed_sprocket_speed): the script's speed ramped at its accel
// limit every physics step (not at the 10 Hz command rate: a staircase would jerk the hull).
void Simulation::impose_drive() {
  const CommandProfile& cp = scenario_.commands;
  const double t = (now_us_ - settle_us_) * 1e-6;
  double v_target = 0.0, w = 0.0;
  if (cp.scripted && t >= 0.0 && t < cp.end_s) script_set_point(t, v_target, w);  // else at rest
  const double dv = cp.accel_limit_m_s2 * scenario_.physics_dt_s;
  imposed_v_ += std::clamp(v_target - imposed_v_, -dv, dv);
  double omega[2];
  sprocket_speeds(imposed_v_, w, omega);
  vehicle_->impose_sprocket_speed(omega);
}

int Simulation::flush_tx(core::CanSink* can) {
  int total = 0;
  auto drain = [&](auto& node, CanNode id) {
    const int n = node.poll_tx(now_us_, tx_, kTxMax);
    if (id == silence_.node && now_us_ >= silence_.from_us && now_us_ < silence_.until_us) {
      frames_silenced_ += n;  // polled (the firmware runs) but never on the bus
      return;
    }
    for (int i = 0; i < n; ++i)
      if (can) can->send(tx_[i]);
    total += n;
  };
  drain(*mc_[0], CanNode::kMotorLeft);
  drain(*mc_[1], CanNode::kMotorRight);
  drain(*imu_, CanNode::kImu);
  drain(*load_cell_, CanNode::kLoadCell);
  frames_sent_ += total;
  return total;
}

int Simulation::step(core::CanSink* can, core::MessageSink* lcm) {
  ++steps_;
  if (scenario_.locked && !locked_applied_ && now_us_ >= settle_us_) {
    vehicle_->lock_suspension();
    locked_applied_ = true;
  }
  scripted_command(can);
  if (scenario_.imposed_sprocket_speed) impose_drive();
  // Firmware control step with the measurements it would read: encoder, current, bus voltage.
  const MotorParams& mo = params_.vehicle.motor;
  for (int s = 0; s < 2; ++s) {
    const SideTruth& tr = vehicle_->side(s);
    const double counts = std::floor(tr.motor_angle_rad / (2.0 * M_PI) * 4096.0);
    const int32_t enc = static_cast<int32_t>(static_cast<uint32_t>(static_cast<int64_t>(counts)));
    // Current and bus-voltage sensors of the controller: seeded bias + white noise.
    const double i_meas =
        tr.current_a + current_bias_[s] + params_.noise.current_noise_a * normal_(rng_);
    const double v_meas = bus_voltage_v_ + params_.noise.voltage_noise_v * normal_(rng_);
    duty_[s] = mc_[s]->control_step(now_us_, enc, i_meas, v_meas, temperature_c_[s]);
  }
  vehicle_->step(scenario_.physics_dt_s, duty_, bus_voltage_v_);
  now_us_ += dt_us_;
  // Battery and motor temperatures (first-order thermal model of the winding).
  bus_voltage_v_ =
      params_.battery_voltage_v - params_.battery_resistance_ohm * vehicle_->battery_current_a();
  for (int s = 0; s < 2; ++s) {
    const double i = vehicle_->side(s).current_a;
    const double t_ss = params_.ambient_temperature_c +
                        params_.motor_thermal_resistance_k_w * i * i * mo.resistance_ohm;
    temperature_c_[s] +=
        (t_ss - temperature_c_[s]) * scenario_.physics_dt_s / params_.motor_thermal_time_s;
  }
  // Ride sample at the CoG.
  double v[3], w[3], a[3];
  vehicle_->hull_velocity(v);
  vehicle_->hull_angular_velocity_body(w);
  vehicle_->hull_position(a);
  ride_.t_s = now_us_ * 1e-6;
  ride_.x_a_m = a[0] * heading0_[0] + a[1] * heading0_[1];
  ride_.cog_vz_m_s = v[2];
  ride_.cog_vx_m_s = v[0] * heading0_[0] + v[1] * heading0_[1];
  ride_.pitch_rate_rad_s = w[1];
  distance_m_ += std::hypot(a[0] - last_pos_[0], a[1] - last_pos_[1]);
  last_pos_[0] = a[0];
  last_pos_[1] = a[1];

  if (now_us_ >= next_sensor_us_) {
    sense(can, lcm);
    next_sensor_us_ += sensor_period_us_;
  }
  const int n = flush_tx(can);
  if (lcm) publish_lcm(lcm);
  return n;
}

void Simulation::sense(core::CanSink* /*can*/, core::MessageSink* /*lcm*/) {
  const SensorNoise& n = params_.noise;
  double q[4];
  vehicle_->hull_quaternion(q);
  // IMU: specific force = mean acceleration over the sample period minus gravity, in the body
  // frame.
  double vel[3];
  vehicle_->point_velocity(n.imu_position_m, vel);
  const double T = sensor_period_us_ * 1e-6;
  double f_world[3] = {0.0, 0.0, params_.vehicle.gravity_m_s2};
  if (have_prev_)
    for (int i = 0; i < 3; ++i) f_world[i] += (vel[i] - prev_imu_vel_[i]) / T;
  for (int i = 0; i < 3; ++i) prev_imu_vel_[i] = vel[i];
  have_prev_ = true;
  double f_body[3], gyro[3];
  world_to_body(q, f_world, f_body);
  vehicle_->hull_angular_velocity_body(gyro);
  double accel_meas[3], gyro_meas[3];
  for (int i = 0; i < 3; ++i) {
    accel_meas[i] = f_body[i] + accel_bias_[i] + n.accel_noise_m_s2 * normal_(rng_);
    gyro_meas[i] = gyro[i] + gyro_bias_[i] + n.gyro_noise_rad_s * normal_(rng_);
  }
  imu_->sample(now_us_, accel_meas, gyro_meas);
  const SideTruth& left = vehicle_->side(0);
  const double fx = left.w3_axle_force_hull[0] + force_bias_[0] + n.force_noise_n * normal_(rng_);
  const double fz = left.w3_axle_force_hull[1] + force_bias_[1] + n.force_noise_n * normal_(rng_);
  const double td = left.drive_torque_nm + torque_bias_ + n.torque_noise_nm * normal_(rng_);
  load_cell_->sample(now_us_, fx, fz, td);
}

void Simulation::set_pose_output(const PoseOutput& o) {
  pose_output_ = o;
  next_fix_us_ = now_us_;
  next_truth_us_ = now_us_;
}

void Simulation::publish_lcm(core::MessageSink* lcm) {
  LcmBuffers& L = *lcm_;
  const bool sensor_tick = (now_us_ % sensor_period_us_) == 0;
  if (patch_rows_per_step_ > 0) advance_patch(lcm, sensor_tick);
  if (!sensor_tick) return;
  const Vehicle& veh = *vehicle_;
  // POLIBOT_CLOCK every sensor tick.
  L.clock.utime = now_us_;
  L.clock.realtime_factor = realtime_factor_;
  lcm->publish(msgs::kClock, L.clock);
  // Ground truth.
  polibot::pose_t& p = L.truth.pose;
  p.utime = now_us_;
  veh.hull_position(p.position_m);
  veh.hull_quaternion(p.orientation);
  veh.hull_rpy(p.rpy_rad);
  veh.hull_velocity(p.velocity_m_s);
  veh.hull_angular_velocity_body(p.angular_velocity_rad_s);
  p.position_std_m = 0.0;
  L.truth.utime = now_us_;
  for (int s = 0; s < 2; ++s) {
    const SideTruth& t = veh.side(s);
    for (int k = 0; k < 4; ++k) {
      L.truth.joint_rad[s][k] = t.joint_rad[k];
      L.truth.normal_load_n[s][k] = t.normal_load_n[k];
    }
    L.truth.track_tension_n[s][0] = t.tension_n[0];
    L.truth.track_tension_n[s][1] = t.tension_n[1];
    L.truth.sinkage_m[s] = t.sinkage_m;
    L.truth.slip[s] = std::isfinite(t.slip) ? std::clamp(t.slip, -10.0, 10.0) : 0.0;
    L.truth.material[s] =
        t.contacts > 0 ? t.material : polibot::sim_ground_truth_t::MATERIAL_UNKNOWN;
  }
  L.truth.distance_travelled_m = distance_m_;
  if (pose_output_.truth_rate_hz <= 0) {
    lcm->publish(msgs::kSimTruth, L.truth);
  } else if (now_us_ >= next_truth_us_) {
    next_truth_us_ += static_cast<int64_t>(std::llround(1e6 / pose_output_.truth_rate_hz));
    lcm->publish(msgs::kSimTruth, L.truth);
  }
  publish_pose(lcm, p);
  publish_patch(lcm, p);
  // Health, 1 Hz.
  if (now_us_ >= next_health_us_) {
    next_health_us_ += 1000000;
    L.health.utime = now_us_;
    const uint8_t faults = static_cast<uint8_t>(mc_[0]->faults() | mc_[1]->faults());
    L.health.state = faults ? polibot::health_t::STATE_DEGRADED : polibot::health_t::STATE_OK;
    L.health.steps = steps_;
    L.health.counter_values[0] = static_cast<int64_t>(frames_sent_);
    L.health.counter_values[1] = static_cast<int64_t>(commands_received_);
    L.health.counter_values[2] = mc_[0]->faults();
    L.health.counter_values[3] = mc_[1]->faults();
    L.health.counter_values[4] = static_cast<int64_t>(imu_->sample_errors());
    L.health.counter_values[5] = static_cast<int64_t>(load_cell_->sample_errors());
    lcm->publish(msgs::kHealth, L.health);
  }
}

// Localisation-source pose (noisy, 50 Hz) and the optional absolute fixes; p: the truth pose.
void Simulation::publish_pose(core::MessageSink* lcm, const polibot::pose_t& p) {
  LcmBuffers& L = *lcm_;
  if (now_us_ >= next_pose_us_) {
    next_pose_us_ += static_cast<int64_t>(1e6 / params_.pose_rate_hz);
    L.pose = p;
    const SensorNoise& n = params_.noise;
    for (int i = 0; i < 2; ++i) {
      pose_offset_[i] = 0.99 * pose_offset_[i] + 0.14 * n.pose_noise_m * normal_(rng_);
      L.pose.position_m[i] += pose_offset_[i] + 0.5 * n.pose_noise_m * normal_(rng_);
    }
    L.pose.position_m[2] += 0.5 * n.pose_noise_m * normal_(rng_);
    L.pose.rpy_rad[2] += n.pose_yaw_noise_rad * normal_(rng_);
    const double cy = std::cos(0.5 * L.pose.rpy_rad[2]), sy = std::sin(0.5 * L.pose.rpy_rad[2]);
    const double cp = std::cos(0.5 * L.pose.rpy_rad[1]), spp = std::sin(0.5 * L.pose.rpy_rad[1]);
    const double cr = std::cos(0.5 * L.pose.rpy_rad[0]), sr = std::sin(0.5 * L.pose.rpy_rad[0]);
    L.pose.orientation[0] = cr * cp * cy + sr * spp * sy;
    L.pose.orientation[1] = sr * cp * cy - cr * spp * sy;
    L.pose.orientation[2] = cr * spp * cy + sr * cp * sy;
    L.pose.orientation[3] = cr * cp * sy - sr * spp * cy;
    L.pose.position_std_m = n.pose_noise_m;
    if (pose_output_.publish_pose) lcm->publish(msgs::kPose, L.pose);
  }
  const PoseOutput& po = pose_output_;
  if (po.fix_rate_hz > 0 && now_us_ >= next_fix_us_ &&
      (po.fix_until_s < 0 || now_us_ <= static_cast<int64_t>(po.fix_until_s * 1e6))) {
    next_fix_us_ += static_cast<int64_t>(1e6 / po.fix_rate_hz);
    polibot::pose_fix_t& f = L.fix;
    f.utime = now_us_;
    f.position_m[0] = p.position_m[0] + po.fix_noise_m * normal_(fix_rng_);
    f.position_m[1] = p.position_m[1] + po.fix_noise_m * normal_(fix_rng_);
    f.has_yaw = po.fix_yaw_noise_rad > 0 ? 1 : 0;
    f.yaw_rad = p.rpy_rad[2] + (f.has_yaw ? po.fix_yaw_noise_rad * normal_(fix_rng_) : 0.0);
    for (auto& row : f.covariance)
      for (double& c : row) c = 0.0;
    f.covariance[0][0] = f.covariance[1][1] = po.fix_noise_m * po.fix_noise_m;
    f.covariance[2][2] = f.has_yaw ? po.fix_yaw_noise_rad * po.fix_yaw_noise_rad : 1.0;
    f.source = polibot::pose_fix_t::SOURCE_SIMULATOR;
    lcm->publish(msgs::kPoseFix, f);
  }
}

// Perceived terrain patch centred on the rover, 2 Hz: the full patch every patch_keyframe_s (and
// the first), in between only what changed (POLIBOT_TERRAIN_PATCH_DELTA; the decoder rebuilds this
// full patch bit for bit). All in the step it comes due, or spread over the next steps
// (set_patch_rows_per_step, advance_patch); a patch not yet sent when the next comes due is
// finished first.
void Simulation::publish_patch(core::MessageSink* lcm, const polibot::pose_t& p) {
  LcmBuffers& L = *lcm_;
  if (now_us_ < next_patch_us_) return;
  next_patch_us_ += static_cast<int64_t>(1e6 / params_.patch_rate_hz);
  if (patch_phase_ != PatchPhase::kIdle) {
    ++patch_catchups_;
    finish_patch(lcm);
  }
  // Snap the window to the terrain grid so cells coincide with DTM cells. A cell's position is
  // computed from its grid index alone, so a terrain cell seen by two patches gets the same
  // bits in both (what the delta encoder compares) whatever the resolution.
  patch_k0x_ = std::floor(p.position_m[0] / L.patch_res - 0.5 * L.patch_cells);
  patch_k0y_ = std::floor(p.position_m[1] / L.patch_res - 0.5 * L.patch_cells);
  patch_utime_ = now_us_;
  patch_row_next_ = 0;
  patch_phase_ = PatchPhase::kSampling;
  if (patch_rows_per_step_ == 0) finish_patch(lcm);  // else: the next steps (advance_patch)
}

// Every phase left of the patch, in this step.
void Simulation::finish_patch(core::MessageSink* lcm) {
  if (patch_phase_ == PatchPhase::kSampling) sample_patch_rows(lcm_->patch_cells);
  while (patch_phase_ == PatchPhase::kEncode) encode_patch(msgs::kPatchMaxCells);
  if (patch_phase_ == PatchPhase::kSend) send_patch(lcm);
}

// One slice of a patch spread over steps: rows of samples, then rows of the keyframe / delta
// encoding (4x as many: comparing or copying a row is cheaper than sampling it), then the send in
// a step that is not a sensor step (those carry the sensor frames and messages already).
void Simulation::advance_patch(core::MessageSink* lcm, bool sensor_tick) {
  switch (patch_phase_) {
    case PatchPhase::kSampling:
      sample_patch_rows(patch_rows_per_step_);
      break;
    case PatchPhase::kEncode:
      encode_patch(4 * patch_rows_per_step_);
      break;
    case PatchPhase::kSend:
      if (!sensor_tick) send_patch(lcm);
      break;
    case PatchPhase::kIdle:
      break;
  }
}

// The next `rows` rows of the patch being sampled (then: encode).
void Simulation::sample_patch_rows(int rows) {
  LcmBuffers& L = *lcm_;
  const double res = L.patch_res;
  const int cells = L.patch_cells;
  const Terrain& ter = *terrain_;
  const int r_end = std::min(cells, patch_row_next_ + rows);
  for (int r = patch_row_next_; r < r_end; ++r) {
    float* row = L.patch.row(r);
    for (int c = 0; c < cells; ++c) {
      const double x = (patch_k0x_ + c + 0.5) * res, y = (patch_k0y_ + r + 0.5) * res;
      const bool inside =
          x >= ter.x_min() && x <= ter.x_max() && y >= ter.y_min() && y <= ter.y_max();
      row[c] = inside ? static_cast<float>(ter.base_height(x, y)) : msgs::kUnknownHeight;
    }
  }
  patch_row_next_ = r_end;
  if (patch_row_next_ < cells) return;
  // Sampled: stamp it and start the keyframe / delta encoding.
  const double c0x = (patch_k0x_ + 0.5) * res, c0y = (patch_k0y_ + 0.5) * res;
  L.patch_stream->begin(L.patch.stamp(patch_utime_, c0x, c0y));
  patch_phase_ = PatchPhase::kEncode;
}

// Up to `rows` rows of the keyframe / delta encoding (then: send).
void Simulation::encode_patch(int rows) {
  if (lcm_->patch_stream->advance(rows)) patch_phase_ = PatchPhase::kSend;
}

void Simulation::send_patch(core::MessageSink* lcm) {
  LcmBuffers& L = *lcm_;
  if (L.patch_stream->is_delta())
    lcm->publish(msgs::kTerrainPatchDelta, L.patch_stream->delta());
  else
    lcm->publish(msgs::kTerrainPatch, L.patch.msg());
  patch_phase_ = PatchPhase::kIdle;
}

}  // namespace polibot::sim
