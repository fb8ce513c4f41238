#pragma once
// polibot-proprio as a core::Node: CAN frames -> CanSampler -> 100 Hz samples (one per step, on the
// node clock) -> TerrainPipeline -> TerrainFilter (raw and filtered decision side by side) ->
// POLIBOT_TERRAIN (terrain_class_t) every window hop and
// POLIBOT_SENSORS (sensor_summary_t) at sensor_publish_hz. Zero heap allocations after
// construction (on_can and step). Parameters: params/proprio.yaml.
#include <memory>
#include <optional>
#include <polibot/sensor_summary_t.hpp>
#include <polibot/terrain_class_t.hpp>
#include <string>

#include "polibot/msgs/channels.hpp"
#include "polibot/core/node.hpp"
#include "polibot/core/params.hpp"
#include "polibot/proprio/can_sampler.hpp"
#include "polibot/proprio/model.hpp"
#include "polibot/proprio/pipeline.hpp"
#include "polibot/proprio/terrain_filter.hpp"

namespace polibot::proprio {

struct ProprioConfig {
  PipelineConfig pipeline;
  SamplerConfig sampler;
  TerrainFilterConfig filter;  // temporal filter over window decisions (params: filter.*)
  int sensor_every_steps = 5;  // 100 Hz / 20 Hz
  // A CAN node (motor controller, IMU or load-cell node) seen before whose newest frame is older
  // than this is silent: counted per node every step, and the health is DEGRADED with the reason
  // (STALE_SENSOR: which node, for how long) while it lasts. params: node_silent_timeout_s.
  int64_t node_silent_us = 500000;
  std::string model_path;  // "" = none
  bool require_model = false;
};

// Reads params/proprio.yaml (calls finish()). Throws core::ParamError naming the key.
ProprioConfig read_proprio_params(core::ParamReader& params);
// read_proprio_params of a file.
ProprioConfig load_proprio_params(const std::string& path);
// The model named by the config: nullopt when model_path is empty or the file is absent and
// require_model is false; throws ModelError if it exists but is invalid or incompatible.
std::optional<Model> load_configured_model(const ProprioConfig& config);

class ProprioNode final : public core::Node {
 public:
  ProprioNode(const ProprioConfig& config, const std::optional<Model>& model);
  const char* name() const override { return "proprio"; }
  int64_t period_us() const override { return period_us_; }
  std::vector<std::string> published_channels() const override {
    return {msgs::kTerrain, msgs::kSensors};
  }
  bool wants_can() const override { return true; }
  void on_can(const can::CanFrame& frame) override;
  void step(int64_t now_us, core::NodeOutputs& out) override;
  int counters(core::Counter* out, int max) const override;
  // "STALE_SENSOR: no CAN frame from <node> for <s> s" while a node is silent, else nullptr.
  const char* health_problem() const override;

  // The last window report (tests).
  const WindowReport& last_report() const { return report_; }
  // The filter (null without a model).
  const TerrainFilter* filter() const { return filter_.get(); }
  int64_t windows() const { return windows_; }

 private:
  void publish_terrain(core::NodeOutputs& out);
  void publish_sensors(int64_t now_us, core::NodeOutputs& out);
  void check_silent_nodes(int64_t now_us);

  ProprioConfig config_;
  int64_t period_us_;
  CanSampler sampler_;
  TerrainPipeline pipeline_;
  std::unique_ptr<TerrainFilter> filter_;
  std::vector<std::string> class_names_;
  SignalInputs inputs_;
  WindowReport report_;
  terrain_class_t terrain_msg_;
  sensor_summary_t sensor_msg_;
  int64_t steps_ = 0, windows_ = 0, windows_classified_ = 0, windows_unknown_ = 0;
  int64_t frames_ok_ = 0, frames_rejected_ = 0;
  // Silent CAN nodes (SensorState::node_time_us order: motor L, motor R, IMU, load cell).
  static constexpr int kCanNodes = 4;
  int64_t silent_steps_[kCanNodes] = {};
  int64_t silent_for_us_[kCanNodes] = {};  // at the last step; 0 = not silent
  mutable char problem_[160] = {};
};

}  // namespace polibot::proprio
