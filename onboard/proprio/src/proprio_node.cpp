#include "polibot/proprio/proprio_node.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "polibot/core/resources.hpp"
#include "polibot/msgs/channels.hpp"

namespace polibot::proprio {

ProprioConfig read_proprio_params(core::ParamReader& p) {
  ProprioConfig c;
  const double rate = p.get_double("sample_rate_hz", 10, 1000);
  const double window_s = p.get_double("window_s", 0.1, 60);
  const double hop_s = p.get_double("hop_s", 0.01, 60);
  const double sensor_hz = p.get_double("sensor_publish_hz", 0.1, rate);
  c.sampler.stale_us =
      static_cast<int64_t>(std::llround(p.get_double("stale_timeout_s", 0.001, 10) * 1e6));
  c.pipeline.max_abs_z = p.get_double("max_abs_z", 1, 1e6);
  const double max_stale_fraction = p.get_double("max_stale_fraction", 0.0, 0.5, 0.0);
  c.node_silent_us = static_cast<int64_t>(
      std::llround(p.get_double("node_silent_timeout_s", 0.01, 60, 0.5) * 1e6));
  if (p.has("filter")) {
    core::ParamReader f = p.child("filter");
    c.filter.switch_probability = f.get_double("switch_probability", 1e-6, 0.5);
    c.filter.hit_probability = f.get_double("hit_probability", 0.5, 0.999999);
    f.finish();
  }
  // A named model must exist (beside this file, else in the share folder): a wrong path is an
  // error at start, never a silent UNKNOWN. No model_file at all: windows are UNKNOWN (no model).
  if (p.has("model_file"))
    c.model_path = core::resolve_resource(
        p.get_string("model_file"),
        std::filesystem::path(p.source_of("model_file")).parent_path().string(),
        p.source() + ": " + p.full_key("model_file"));
  c.require_model = p.get_bool("require_model", false);
  core::ParamReader v = p.child("vehicle");
  VehicleConstants& k = c.pipeline.vehicle;
  k.sprocket_radius_m = v.get_double("sprocket_radius_m", 0.01, 1.0);
  c.sampler.gear_ratio = v.get_double("gear_ratio", 1, 1000);
  const double kt = v.get_double("motor_torque_constant_nm_per_a", 1e-4, 10);
  const double gear_eff = v.get_double("gearbox_efficiency", 0.1, 1.0);
  k.torque_per_amp_nm_a = kt * c.sampler.gear_ratio * gear_eff;     // k_T, Eq. 3.15
  k.motor_efficiency = v.get_double("motor_efficiency", 0.1, 1.0);  // eta, Eq. 3.10
  k.track_vertical_stiffness_n_m = v.get_double("track_vertical_stiffness_n_per_mm", 1, 1e7) * 1e3;
  k.fz_min_n = v.get_double("fz_min_n", 0.01, 1e4);
  k.speed_min_rad_s = v.get_double("min_speed_m_s", 1e-4, 1.0) / k.sprocket_radius_m;
  v.finish();
  p.finish();
  c.pipeline.rate_hz = rate;
  c.pipeline.window_samples = static_cast<int>(std::lround(window_s * rate));
  c.pipeline.hop_samples = static_cast<int>(std::lround(hop_s * rate));
  if (c.pipeline.window_samples < 2) p.fail("window_s", "window shorter than 2 samples");
  if (c.pipeline.hop_samples < 1 || c.pipeline.hop_samples > c.pipeline.window_samples)
    p.fail("hop_s", "hop must be 1 sample .. window_s");
  c.sensor_every_steps = std::max(1, static_cast<int>(std::lround(rate / sensor_hz)));
  c.pipeline.max_stale_samples =
      static_cast<int>(std::floor(max_stale_fraction * c.pipeline.window_samples));
  return c;
}

ProprioConfig load_proprio_params(const std::string& path) {
  core::ParamReader r = core::ParamReader::from_file(path);
  return read_proprio_params(r);
}

std::optional<Model> load_configured_model(const ProprioConfig& c) {
  if (c.model_path.empty()) {
    if (c.require_model) throw ModelError("model_file: required (require_model: true) but empty");
    return std::nullopt;
  }
  if (!std::filesystem::exists(c.model_path)) {
    if (c.require_model) throw ModelError(c.model_path + ": model file not found");
    return std::nullopt;
  }
  Model m = Model::load(c.model_path);
  m.check_compatible(signals_from_inputs(kAllInputs), c.pipeline.window_samples,
                     c.pipeline.hop_samples, c.pipeline.rate_hz, c.model_path);
  return m;
}

ProprioNode::ProprioNode(const ProprioConfig& config, const std::optional<Model>& model)
    : config_(config),
      period_us_(static_cast<int64_t>(std::llround(1e6 / config.pipeline.rate_hz))),
      sampler_(config.sampler),
      pipeline_(config.pipeline, model ? &*model : nullptr) {
  if (model) {
    class_names_ = model->class_names;
    filter_ = std::make_unique<TerrainFilter>(model->n_classes(), config.filter);
  }
  terrain_msg_.class_name.reserve(64);
  terrain_msg_.reason_detail.reserve(128);
  terrain_msg_.class_name = "unknown";
  terrain_msg_.filtered_class_name.reserve(64);
  terrain_msg_.filtered_class_name = "unknown";
}

void ProprioNode::on_can(const can::CanFrame& frame) {
  if (sampler_.on_frame(frame)) {
    ++frames_ok_;
  } else {
    ++frames_rejected_;
  }
}

void ProprioNode::step(int64_t now_us, core::NodeOutputs& out) {
  uint32_t ever_seen = 0;
  sampler_.sample(now_us, inputs_, ever_seen);
  if (pipeline_.push(inputs_, ever_seen, now_us, report_)) {
    ++windows_;
    if (report_.result.class_id >= 0) {
      ++windows_classified_;
    } else {
      ++windows_unknown_;
    }
    publish_terrain(out);
  }
  if (steps_ % config_.sensor_every_steps == 0) publish_sensors(now_us, out);
  check_silent_nodes(now_us);
  ++steps_;
}

namespace {
const char* const kCanNodeNames[] = {"motor_left", "motor_right", "imu", "loadcell"};
}  // namespace

void ProprioNode::check_silent_nodes(int64_t now_us) {
  const SensorState& s = sampler_.state();
  for (int i = 0; i < kCanNodes; ++i) {
    const int64_t t = s.node_time_us[i];
    const int64_t age = t < 0 ? 0 : now_us - t;
    silent_for_us_[i] = age > config_.node_silent_us ? age : 0;
    if (silent_for_us_[i]) ++silent_steps_[i];
  }
}

const char* ProprioNode::health_problem() const {
  int pos = 0;
  for (int i = 0; i < kCanNodes; ++i) {
    if (!silent_for_us_[i]) continue;
    const int n = std::snprintf(problem_ + pos, sizeof problem_ - pos, "%s%s %.2f s",
                                pos ? ", " : "STALE_SENSOR: no CAN frame from ", kCanNodeNames[i],
                                silent_for_us_[i] * 1e-6);
    if (n < 0 || n >= static_cast<int>(sizeof problem_) - pos) break;
    pos += n;
  }
  return pos ? problem_ : nullptr;
}

void ProprioNode::publish_terrain(core::NodeOutputs& out) {
  const Classification& r = report_.result;
  terrain_class_t& m = terrain_msg_;
  m.utime = report_.end_us;
  m.window_start_utime = report_.start_us;
  m.class_id = static_cast<int8_t>(r.class_id);
  if (r.class_id >= 0) {
    m.class_name.assign(class_names_[r.class_id]);  // fits the reserved capacity: no allocation
  } else {
    m.class_name.assign("unknown");
  }
  m.difficulty = r.difficulty;
  m.reason = static_cast<int8_t>(r.reason);
  m.reason_detail.assign(r.reason_detail);
  m.confidence = r.confidence;
  m.n_classes = static_cast<int8_t>(r.n_classes);
  for (int i = 0; i < 8; ++i) m.votes[i] = i < r.n_classes ? r.votes[i] : 0;
  m.n_pairs = static_cast<int8_t>(r.n_pairs);
  for (int i = 0; i < 28; ++i) m.decision_values[i] = i < r.n_pairs ? r.decision[i] : 0.0;
  m.n_features = static_cast<int16_t>(r.n_features);
  for (int i = 0; i < 80; ++i) m.features[i] = i < r.n_features ? r.features[i] : 0.0;
  m.n_samples = report_.n_samples;
  const int fc = filter_ ? filter_->update(r.class_id) : kClassUnknown;
  m.filtered_class_id = static_cast<int8_t>(fc);
  m.filtered_class_name.assign(fc >= 0 ? class_names_[fc].c_str() : "unknown");
  m.filtered_difficulty =
      fc >= 0 ? pipeline_.classifier()->model().difficulty[fc] : kDifficultyUnknown;
  m.filtered_probability = filter_ ? filter_->probability() : 0.0;
  out.lcm.publish(msgs::kTerrain, m);
}

void ProprioNode::publish_sensors(int64_t now_us, core::NodeOutputs& out) {
  const SensorState& s = sampler_.state();
  sensor_summary_t& m = sensor_msg_;
  m.utime = now_us;
  for (int a = 0; a < 3; ++a) {
    m.accel_m_s2[a] = s.accel_m_s2[a];
    m.gyro_rad_s[a] = s.gyro_rad_s[a];
  }
  for (int i = 0; i < 2; ++i) {
    m.sprocket_speed_rad_s[i] = s.sprocket_rad_s[i];
    m.motor_current_a[i] = s.current_a[i];
    m.pwm_duty[i] = s.pwm[i];
    m.bus_voltage_v[i] = s.bus_v[i];
    m.motor_temp_c[i] = s.temp_c[i];
  }
  m.axle_force_x_n = s.fx_n;
  m.axle_force_z_n = s.fz_n;
  m.drive_torque_nm = s.td_nm;
  // SENSOR_MOTOR_LEFT, _RIGHT, _IMU, _LOADCELL, _TORQUE (torque is in the load-cell frame).
  const int64_t t[5] = {s.node_time_us[0], s.node_time_us[1], s.node_time_us[2], s.node_time_us[3],
                        s.node_time_us[3]};
  for (int i = 0; i < 5; ++i) m.sample_age_us[i] = t[i] < 0 ? -1 : now_us - t[i];
  m.frames_ok = frames_ok_;
  m.frames_rejected = frames_rejected_;
  out.lcm.publish(msgs::kSensors, m);
}

int ProprioNode::counters(core::Counter* out, int max) const {
  const core::Counter all[] = {
      {"can_rx_ok", frames_ok_},
      {"can_rx_rejected", frames_rejected_},
      {"can_rx_lost", static_cast<int64_t>(sampler_.decoder().lost_frames())},
      {"windows", windows_},
      {"windows_classified", windows_classified_},
      {"windows_unknown", windows_unknown_},
      {"can_silent_steps_motor_left", silent_steps_[0]},
      {"can_silent_steps_motor_right", silent_steps_[1]},
      {"can_silent_steps_imu", silent_steps_[2]},
      {"can_silent_steps_loadcell", silent_steps_[3]},
  };
  int n = std::min<int>(max, sizeof all / sizeof all[0]);
  for (int i = 0; i < n; ++i) out[i] = all[i];
  // One counter per rejection reason of the codec (can_rx_rejected is their sum).
  static const auto names = [] {
    std::array<std::array<char, 48>, can::kRejectCount> t{};
    for (size_t r = 1; r < can::kRejectCount; ++r)
      std::snprintf(t[r].data(), t[r].size(), "can_rx_rejected_%s",
                    can::reject_name(static_cast<can::Reject>(r)));
    return t;
  }();
  const can::Decoder& d = sampler_.decoder();
  for (size_t r = 1; r < can::kRejectCount && n < max; ++r)
    out[n++] = {names[r].data(), static_cast<int64_t>(d.rejected(static_cast<can::Reject>(r)))};
  return n;
}

}  // namespace polibot::proprio
