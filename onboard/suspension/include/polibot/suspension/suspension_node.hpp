#pragma once
// polibot-suspension's Node: the analytical suspension model online (thesis 3.2.2, issue 5).
// Inputs:  POLIBOT_POSE (pose_t), POLIBOT_TERRAIN_PATCH (terrain_patch_t, optional) and
//          POLIBOT_TERRAIN_PATCH_DELTA (terrain_patch_delta_t, through msgs::TerrainPatchDecoder).
// Output:  POLIBOT_SUSPENSION (suspension_state_t) every period (20 Hz).
// Each step: sample the terrain under each track from the newest patch (flat ground when there
// is none, it is stale, or a cell is unknown), warm-start the model of each side from its last
// good solution, publish pose, loads, tensions, springs and KPIs; compare the predicted pitch
// with the measured one; flag low track tension and lost wheel contact; sinkage per track.
// A failed solve publishes STATUS_STALE with the last good state (never NaN) and is counted.
// The step and on_lcm do not allocate (model, decode buffers and table are built at init).
#include <array>
#include <memory>
#include <string>

#include "polibot/msgs/channels.hpp"
#include "polibot/core/node.hpp"
#include "polibot/core/params.hpp"
#include "polibot/core/world.hpp"
#include "polibot/msgs/terrain_patch.hpp"
#include "polibot/pose_t.hpp"
#include "polibot/suspension/geometry.hpp"
#include "polibot/suspension/model.hpp"
#include "polibot/suspension/sinkage.hpp"
#include "polibot/suspension_state_t.hpp"

namespace polibot::suspension {

struct SuspensionNodeConfig {
  std::string geometry_file;
  int64_t period_us = 50000;
  int64_t pose_timeout_us = 500000;
  int64_t patch_timeout_us = 2000000;
  double profile_x_min_m = -0.3, profile_x_max_m = 1.0;
  int profile_samples = 66;
  double w3_ahead_of_pose_m = 0.304;
  double low_tension_threshold_n = 10.0;
  int max_iterations = 30;
  // Eq. 3.76 parameters of the ground under the rover and g (m/s^2) for the sinkage_m field,
  // from the world description (world.yaml's soils.sand, gravity_m_s2).
  BekkerParams sinkage_bekker{1.0, 0.0, 0.0};
  double sinkage_gravity_m_s2 = 9.81;
};

// Reads and validates suspension.yaml (throws core::ParamError naming the key); calls finish().
// Geometry, gravity and the soil under the rover (the world's sand entry: the conservative
// choice, as in the planner's cost c4) come from the stack's world description.
SuspensionNodeConfig read_suspension_params(core::ParamReader& params, const core::World& world);

class SuspensionNode final : public core::Node {
 public:
  // Loads the geometry, solves the baseline and builds the sinkage table (throws on failure).
  explicit SuspensionNode(const SuspensionNodeConfig& config);
  SuspensionNode(const SuspensionNodeConfig& config, const PolibotGeometry& geometry);
  ~SuspensionNode() override;

  const char* name() const override { return "suspension"; }
  int64_t period_us() const override { return config_.period_us; }
  std::vector<std::string> lcm_channels() const override;
  std::vector<std::string> published_channels() const override { return {msgs::kSuspension}; }
  void on_lcm(const char* channel, const uint8_t* data, int size, int64_t utime) override;
  void step(int64_t now_us, core::NodeOutputs& out) override;
  int counters(core::Counter* out, int max) const override;

  const polibot::suspension_state_t& last_published() const { return msg_; }

 private:
  void fill_side(const SuspensionSolution& s, polibot::suspension_side_t& side) const;
  bool sample_profile(int side, double* heights) const;

  SuspensionNodeConfig config_;
  PolibotGeometry geometry_;
  SuspensionModel model_;
  std::unique_ptr<SinkageService> sinkage_;
  polibot::pose_t pose_{};
  bool have_pose_ = false;
  int64_t pose_rx_us_ = 0;
  std::unique_ptr<msgs::TerrainPatchDecoder> patch_;  // 100 kB decode buffer, allocated at init
  bool have_patch_ = false;
  int64_t patch_rx_us_ = 0;
  std::array<SampledTerrain, 2> terrain_;
  std::array<SuspensionSolution, 2> last_good_;
  std::array<ModelVector, 2> warm_;
  polibot::suspension_state_t msg_{};
  int64_t solves_ok_ = 0, solves_failed_ = 0, bad_messages_ = 0, no_input_steps_ = 0,
          flat_fallback_steps_ = 0;
};

}  // namespace polibot::suspension
