#include "polibot/suspension/suspension_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "polibot/msgs/channels.hpp"

namespace polibot::suspension {
namespace {
constexpr const char* kPoseChannel = msgs::kPose;
constexpr const char* kPatchChannel = msgs::kTerrainPatch;
constexpr const char* kOutChannel = msgs::kSuspension;

bool finite_solution(const SuspensionSolution& s) {
  return SuspensionModel::pack(s).allFinite() && std::isfinite(s.sigma_n) &&
         std::isfinite(s.residual_norm) && std::isfinite(s.spring_length_m[0]) &&
         std::isfinite(s.spring_length_m[1]) && std::isfinite(s.spring_length_m[2]);
}
}  // namespace

SuspensionNodeConfig read_suspension_params(core::ParamReader& p, const core::World& world) {
  SuspensionNodeConfig c;
  c.geometry_file = world.geometry_file;
  c.period_us = p.get_int("period_us", 1000, 10000000);
  c.pose_timeout_us = p.get_int("pose_timeout_us", 1000, 60000000);
  c.patch_timeout_us = p.get_int("patch_timeout_us", 1000, 600000000);
  c.profile_x_min_m = p.get_double("profile_x_min_m", -5.0, 0.0);
  c.profile_x_max_m = p.get_double("profile_x_max_m", 0.7, 5.0);
  c.profile_samples =
      static_cast<int>(p.get_int("profile_samples", 2, SampledTerrain::kMaxSamples));
  c.w3_ahead_of_pose_m = p.get_double("w3_ahead_of_pose_m", -2.0, 2.0);
  c.low_tension_threshold_n = p.get_double("low_tension_threshold_n", -1e4, 1e4);
  c.max_iterations = static_cast<int>(p.get_int("max_iterations", 1, 1000));
  p.finish();
  c.sinkage_gravity_m_s2 = world.gravity_m_s2;
  const core::WorldSoil& sand = world.soils[core::kWorldSand];
  if (sand.rigid || !(sand.k_phi > 0.0))
    throw core::ParamError(world.source + ": soils.sand must be a soft soil with k_phi > 0");
  c.sinkage_bekker = sand;
  return c;
}

SuspensionNode::SuspensionNode(const SuspensionNodeConfig& config)
    : SuspensionNode(config, load_geometry(config.geometry_file)) {}

SuspensionNode::SuspensionNode(const SuspensionNodeConfig& config, const PolibotGeometry& geometry)
    : config_(config),
      geometry_(geometry),
      model_(geometry),
      patch_(std::make_unique<msgs::TerrainPatchDecoder>()) {
  model_.options().max_iterations = config_.max_iterations;
  SinkageOptions sinkage_options;
  sinkage_options.gravity_m_s2 = config_.sinkage_gravity_m_s2;
  sinkage_ = std::make_unique<SinkageService>(geometry_, sinkage_options);
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  const SuspensionSolution base = model_.solve(in);
  if (!base.ok())
    throw std::runtime_error("polibot-suspension: baseline configuration does not solve");
  for (int s = 0; s < 2; ++s) {
    last_good_[s] = base;
    warm_[s] = SuspensionModel::pack(base);
  }
  msg_.status_detail.reserve(32);  // short fixed texts afterwards: no allocation in step()
  msg_.status_detail = "init";
  for (int s = 0; s < 2; ++s) fill_side(base, msg_.side[s]);
}

SuspensionNode::~SuspensionNode() = default;

std::vector<std::string> SuspensionNode::lcm_channels() const {
  return {kPoseChannel, kPatchChannel, msgs::kTerrainPatchDelta};
}

void SuspensionNode::on_lcm(const char* channel, const uint8_t* data, int size, int64_t utime) {
  if (std::strcmp(channel, kPoseChannel) == 0) {
    if (pose_.decode(data, 0, size) < 0) {
      ++bad_messages_;
      return;
    }
    bool ok = true;
    for (int i = 0; i < 3; ++i)
      ok = ok && std::isfinite(pose_.position_m[i]) && std::isfinite(pose_.rpy_rad[i]);
    if (!ok) {
      ++bad_messages_;
      have_pose_ = false;  // a NaN pose is no pose
      return;
    }
    have_pose_ = true;
    pose_rx_us_ = utime;
  } else if (msgs::TerrainPatchDecoder::is_patch_channel(channel)) {
    if (!patch_->decode_channel(channel, data, size)) {
      ++bad_messages_;
      // A bad full patch drops the patch (as always); a rejected delta (counted per reason by the
      // decoder) leaves the held, valid patch in use until patch_timeout_us after it arrived.
      if (std::strcmp(channel, kPatchChannel) == 0) have_patch_ = false;
      return;
    }
    have_patch_ = true;
    patch_rx_us_ = utime;
  }
}

bool SuspensionNode::sample_profile(int side, double* heights) const {
  const double yaw = pose_.rpy_rad[2];
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double lat = (side == 0 ? 0.5 : -0.5) * geometry_.track_gauge_m;  // y left
  const int n = config_.profile_samples;
  const double dx = (config_.profile_x_max_m - config_.profile_x_min_m) / (n - 1);
  const msgs::TerrainPatchView p = patch_->view();
  double h0 = 0.0;
  for (int k = 0; k <= n; ++k) {
    // k == n: the reference point X = 0 (W3's contact), subtracted so that f_te(0) = 0.
    const double X = (k == n) ? 0.0 : config_.profile_x_min_m + k * dx;
    const double fwd = config_.w3_ahead_of_pose_m - X;  // thesis X is rearward
    const double mx = pose_.position_m[0] + c * fwd - s * lat;
    const double my = pose_.position_m[1] + s * fwd + c * lat;
    const double u = (mx - p.origin_x_m) / p.resolution_m, v = (my - p.origin_y_m) / p.resolution_m;
    if (!(u >= 0.0 && v >= 0.0 && u <= p.cols - 1 && v <= p.rows - 1)) return false;
    const int i = std::min(static_cast<int>(v), p.rows - 2),
              j = std::min(static_cast<int>(u), p.cols - 2);
    const double fu = u - j, fv = v - i;
    const float* r0 = p.height_m + static_cast<std::ptrdiff_t>(i) * p.row_stride;
    const float* r1 = r0 + p.row_stride;
    const float a = r0[j], b = r0[j + 1], cc = r1[j], d = r1[j + 1];
    const float unknown = p.unknown_height;
    if (a <= unknown + 1 || b <= unknown + 1 || cc <= unknown + 1 || d <= unknown + 1) return false;
    const double h = (1 - fu) * (1 - fv) * a + fu * (1 - fv) * b + (1 - fu) * fv * cc + fu * fv * d;
    if (!std::isfinite(h)) return false;
    if (k == n)
      h0 = h;
    else
      heights[k] = h;
  }
  for (int k = 0; k < n; ++k) heights[k] -= h0;
  return true;
}

void SuspensionNode::fill_side(const SuspensionSolution& s,
                               polibot::suspension_side_t& side) const {
  side.x_a_m = s.config.x_a_m;
  side.z_a_m = s.config.z_a_m;
  side.theta_rad = s.config.theta_rad;
  for (int i = 0; i < 4; ++i) {
    side.joint_rad[i] = s.config.joint_rad[i];
    side.normal_load_n[i] = s.normal_n[i];
    side.tangential_load_n[i] = s.tangential_n[i];
  }
  side.tension_n[0] = s.t1_n;
  side.tension_n[1] = s.t2_n;
  for (int i = 0; i < 3; ++i) {
    side.spring_force_n[i] = s.spring_force_n[i];
    side.spring_length_m[i] = s.spring_length_m[i];
  }
  side.n_contact = static_cast<int8_t>(s.n_contact);
  side.sigma_n = s.sigma_n;
  side.residual = s.residual_norm;
  side.solver_status = static_cast<int8_t>(s.status);
  side.iterations = s.iterations;
}

void SuspensionNode::step(int64_t now_us, core::NodeOutputs& out) {
  msg_.utime = now_us;
  if (!have_pose_ || now_us - pose_rx_us_ > config_.pose_timeout_us) {
    ++no_input_steps_;
    msg_.status = polibot::suspension_state_t::STATUS_NO_INPUT;
    msg_.status_detail = "no pose";
    msg_.solves_ok = solves_ok_;
    msg_.solves_failed = solves_failed_;
    out.lcm.publish(kOutChannel, msg_);
    return;
  }
  const bool patch_fresh = have_patch_ && now_us - patch_rx_us_ <= config_.patch_timeout_us;
  const int n = config_.profile_samples;
  const double dx = (config_.profile_x_max_m - config_.profile_x_min_m) / (n - 1);
  bool failed = false;
  for (int side = 0; side < 2; ++side) {
    std::array<double, SampledTerrain::kMaxSamples> h{};
    bool have = patch_fresh && sample_profile(side, h.data());
    if (have) have = terrain_[side].set(config_.profile_x_min_m, dx, h.data(), n);
    if (!have) {
      h.fill(0.0);  // flat terrain when there is no usable patch
      terrain_[side].set(config_.profile_x_min_m, dx, h.data(), n);
      ++flat_fallback_steps_;
    }
    ModelInputs in;
    in.terrain = &terrain_[side];
    SuspensionSolution s = model_.solve_warm(in, warm_[side]);
    if (!s.ok() || !finite_solution(s)) s = model_.solve_warm(in, model_.initial_guess(in));
    if (s.ok() && finite_solution(s)) {
      last_good_[side] = s;
      warm_[side] = SuspensionModel::pack(s);
      ++solves_ok_;
    } else {
      ++solves_failed_;
      failed = true;
    }
    fill_side(last_good_[side], msg_.side[side]);
    if (!s.ok()) msg_.side[side].solver_status = static_cast<int8_t>(s.status);  // this step's
  }
  msg_.status =
      failed ? polibot::suspension_state_t::STATUS_STALE : polibot::suspension_state_t::STATUS_OK;
  msg_.status_detail = failed ? "solver failed" : "ok";
  msg_.pitch_predicted_rad =
      0.5 * (last_good_[0].config.theta_rad + last_good_[1].config.theta_rad);
  msg_.pitch_measured_rad = pose_.rpy_rad[1];
  double t_min = 1e300;
  bool lost = false;
  for (int side = 0; side < 2; ++side) {
    t_min = std::min({t_min, last_good_[side].t1_n, last_good_[side].t2_n});
    lost = lost || last_good_[side].n_contact < 4;
  }
  msg_.low_tension_warning = t_min < config_.low_tension_threshold_n;
  msg_.lost_contact_warning = lost;
  // Sinkage: delta > 0 nose up = -pitch (REP-103 pitch > 0 is nose down); roll > 0 lifts the left
  // side, which loads the right track, i.e. gamma = -roll in Eqs. 3.74-3.75.
  TrackSinkage ts;
  if (sinkage_->sinkage(-pose_.rpy_rad[1], -pose_.rpy_rad[0], config_.sinkage_bekker, ts)) {
    msg_.sinkage_m[0] = ts.sinkage_m[0];
    msg_.sinkage_m[1] = ts.sinkage_m[1];
  }
  msg_.solves_ok = solves_ok_;
  msg_.solves_failed = solves_failed_;
  out.lcm.publish(kOutChannel, msg_);
}

int SuspensionNode::counters(core::Counter* out, int max) const {
  const core::Counter all[] = {{"solves_ok", solves_ok_},
                               {"solves_failed", solves_failed_},
                               {"bad_messages", bad_messages_},
                               {"no_input_steps", no_input_steps_},
                               {"flat_terrain_fallbacks", flat_fallback_steps_}};
  int n = std::min(max, static_cast<int>(sizeof(all) / sizeof(all[0])));
  for (int i = 0; i < n; ++i) out[i] = all[i];
  // The delta path of the patch decoder: applied, and rejected per reason.
  for (int i = 0; i < msgs::TerrainPatchDecoder::kNumDeltaCounters && n < max; ++i)
    out[n++] = {msgs::TerrainPatchDecoder::delta_counter_name(i), patch_->delta_counter_value(i)};
  return n;
}

}  // namespace polibot::suspension
