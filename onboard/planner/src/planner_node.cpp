#include "polibot/planner/planner_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "polibot/core/lcm_decode.hpp"
#include "polibot/maps/dtm.hpp"
#include "polibot/maps/mars_terrain.hpp"
#include "polibot/msgs/channels.hpp"

namespace polibot::planner {
// The map names this file uses (library polibot_maps).
using maps::Dtm;
using maps::generate_mars_scenario;
using maps::kMaterialGravel;
using maps::kMaterialPaved;
using maps::kMaterialSand;
using maps::kMaterialUnknown;
using maps::load_dtm;
using maps::load_material_map;
using maps::MarsTerrain;
using maps::MarsTerrainParams;
namespace {
constexpr const char* kChPose = msgs::kPose;
constexpr const char* kChPatch = msgs::kTerrainPatch;
constexpr const char* kChPatchDelta = msgs::kTerrainPatchDelta;
constexpr const char* kChTerrain = msgs::kTerrain;
constexpr const char* kChStatus = msgs::kPlannerStatus;
constexpr const char* kChGlobal = msgs::kPathGlobal;
constexpr const char* kChLocal = msgs::kPathLocal;
constexpr int kLocalPathCapacity = 1024;  // points of the local planner's path buffer
constexpr const char* kChDrive = msgs::kDriveCommand;
constexpr const char* kChOdometry = msgs::kOdometry;

// Angle to [-pi, pi] in O(1) for any finite input (a subtraction loop spins for ever on 1e20).
double wrap(double a) { return std::remainder(a, 2 * M_PI); }

// Poses beyond these are not a rover on a map (checked before anything is applied).
constexpr double kMaxAbsPositionM = 1e7;
constexpr double kMaxAbsAngleRad = 1e4;

bool all_finite(const double* v, int n, double bound) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i]) || std::fabs(v[i]) > bound) return false;
  return true;
}

// Material from the classifier's class name, else from its difficulty (Table 4.4 scale).
int material_of(int8_t class_id, const std::string& class_name, int8_t difficulty) {
  if (class_id == terrain_class_t::CLASS_UNKNOWN) return kMaterialUnknown;
  const char* n = class_name.c_str();
  auto has = [&](const char* s) { return std::strstr(n, s) != nullptr; };
  if (has("sand") || has("regolith") || has("UNPLOUGHED") || has("unploughed"))
    return kMaterialSand;
  if (has("gravel") || has("dirt") || has("DIRT") || has("PLOUGHED") || has("ploughed"))
    return kMaterialGravel;
  if (has("paved") || has("concrete") || has("CONCRETE") || has("asphalt") || has("bedrock"))
    return kMaterialPaved;
  switch (difficulty) {
    case terrain_class_t::DIFFICULTY_LOW:
      return kMaterialPaved;
    case terrain_class_t::DIFFICULTY_MEDIUM:
      return kMaterialGravel;
    case terrain_class_t::DIFFICULTY_HIGH:
      return kMaterialSand;
    default:
      return kMaterialUnknown;
  }
}

int material_of(const terrain_class_t& t) {
  return material_of(t.class_id, t.class_name, t.difficulty);
}
int filtered_material_of(const terrain_class_t& t) {
  return material_of(t.filtered_class_id, t.filtered_class_name, t.filtered_difficulty);
}
const char* material_name(int m) {
  static const char* names[] = {"paved", "gravel", "sand"};
  return m >= 0 && m <= 2 ? names[m] : "unknown";
}

void set_detail(planner_status_t& s, const char* text) {
  s.reason_detail.assign(text, std::min<size_t>(std::strlen(text), s.reason_detail.capacity()));
}

// hapf.shorten: path shortening of the candidates (path_shortening.hpp).
void read_shorten_params(core::ParamReader s, ShortenParams* out) {
  const ShortenParams d;
  out->enabled = s.get_bool("enabled", d.enabled);
  out->relax_passes = static_cast<int>(s.get_int("relax_passes", 0, 1000, d.relax_passes));
  out->smoothing_passes = static_cast<int>(s.get_int("smoothing_passes", 0, 8, d.smoothing_passes));
  out->resample_cells = s.get_double("resample_cells", 0.0, 100.0, d.resample_cells);
  out->keep_streamline_min_clearance =
      s.get_bool("keep_streamline_min_clearance", d.keep_streamline_min_clearance);
  out->all_candidates = s.get_bool("all_candidates", d.all_candidates);
  out->hold_terrain = s.get_bool("hold_terrain", d.hold_terrain);
  out->min_clearance_m = s.get_double("min_clearance_m", 0.0, 20.0, d.min_clearance_m);
  s.finish();
}
}  // namespace

PlannerNodeConfig read_planner_config(core::ParamReader& r, const core::World& world) {
  PlannerNodeConfig c;
  {
    core::ParamReader m = r.child("map");
    // Path keys: a missing file is an error naming the key (and the file, when it exists but
    // cannot be loaded: PlannerNode prefixes the loader's error with dtm_source /
    // materials_source).
    c.dtm_path = m.has("dtm") ? m.get_existing_path("dtm") : "";
    c.materials_path = m.has("materials") ? m.get_existing_path("materials") : "";
    c.dtm_source = r.source() + ": parameter '" + m.full_key("dtm") + "'";
    c.materials_source = r.source() + ": parameter '" + m.full_key("materials") + "'";
    c.synthetic_seed = static_cast<uint64_t>(m.get_int("synthetic_seed", 0, 1LL << 40, 1));
    c.downsample = static_cast<int>(m.get_int("downsample", 1, 16, 2));
    c.alpha_rad = m.get_double("max_safe_slope_deg", 1.0, 60.0, 20.0) * M_PI / 180.0;
    m.finish();
  }
  if (r.has("goal_m")) {
    const auto g = r.get_double_list("goal_m", -1e7, 1e7, 2);
    c.goal_m[0] = g[0];
    c.goal_m[1] = g[1];
    c.goal_from_map = false;
  } else if (!c.dtm_path.empty()) {
    r.fail("goal_m", "required when map.dtm is given");
  }
  {
    core::ParamReader h = r.child("hapf");
    c.hapf.n_headings = static_cast<int>(h.get_int("n_headings", 1, 360, 12));
    const auto w = h.get_double_list("weights", 0.0, 1.0, 4);
    double sum = 0;
    for (int k = 0; k < 4; ++k) sum += c.hapf.weights[k] = w[k];
    if (std::fabs(sum - 1.0) > 1e-6) h.fail("weights", "weights must sum to 1 (Eq. 3.56)");
    c.hapf.solver.tolerance = h.get_double("tolerance", 1e-14, 1e-3, 1e-10);
    c.hapf.solver.max_iterations = static_cast<int>(h.get_int("max_iterations", 1, 100000, 400));
    // Bounded start escape (HapfParams::start_escape_m): 0 = off.
    c.hapf.start_escape_m = h.get_double("start_escape_m", 0.0, 20.0, 1.5);
    if (h.has("shorten")) read_shorten_params(h.child("shorten"), &c.hapf.shorten);
    h.finish();
  }
  {
    core::ParamReader l = r.child("local");
    c.local.window_m = l.get_double("window_m", 4.0, 200.0, 40.0);
    c.local.max_iterations = static_cast<int>(l.get_int("max_iterations", 1, 1000, 4));
    c.local.tolerance = l.get_double("tolerance", 1e-14, 1e-2, 1e-8);
    c.local.source_strength = l.get_double("source_strength", 0.0, 1e3, 1.0);
    c.local.source_d0_m = l.get_double("source_d0_m", 0.05, 50.0, 1.5);
    c.local.sink_strength = l.get_double("sink_strength", 0.0, 1e3, 2.0);
    c.local.sink_d0_m = l.get_double("sink_d0_m", 0.05, 100.0, 8.0);
    c.local.deviation_m = l.get_double("deviation_m", 0.0, 100.0, 1.0);
    c.local.lookahead_m = l.get_double("lookahead_m", 0.0, 100.0, 5.0);
    c.local.path_length_m = l.get_double("path_length_m", 1.0, 100.0, 10.0);
    l.finish();
  }
  {
    core::ParamReader d = r.child("drive");
    c.max_speed_m_s = d.get_double("max_speed_m_s", 0.0, 2.0, 0.4);
    c.max_yaw_rate_rad_s = d.get_double("max_yaw_rate_rad_s", 0.0, 5.0, 0.6);
    c.yaw_gain = d.get_double("yaw_gain", 0.0, 20.0, 1.5);
    c.turn_in_place_rad = d.get_double("turn_in_place_deg", 0.0, 180.0, 45.0) * M_PI / 180.0;
    c.pursuit_lookahead_m = d.get_double("lookahead_m", 0.05, 20.0, 1.0);
    c.goal_tolerance_m = d.get_double("goal_tolerance_m", 0.05, 20.0, 1.0);
    c.slow_down_m = d.get_double("slow_down_m", 0.0, 50.0, 3.0);
    c.max_sprocket_rad_s = d.get_double("max_sprocket_rad_s", 0.1, 32.0, 6.0);
    c.track_slip = d.get_double("track_slip", 0.0, 0.9, 0.0);
    c.pose_timeout_s = d.get_double("pose_timeout_s", 0.01, 10.0, 0.5);
    d.finish();
  }
  {
    core::ParamReader p = r.child("replan");
    c.replan_cost_threshold = p.get_double("cost_increase_threshold", 0.0, 10.0, 0.25);
    c.terrain_ahead_m = p.get_double("terrain_ahead_m", 0.0, 50.0, 3.0);
    c.terrain_radius_m = p.get_double("terrain_radius_m", 0.0, 50.0, 1.5);
    c.replan_min_interval_s = p.get_double("min_interval_s", 0.0, 600.0, 5.0);
    c.stuck_cycles_replan = static_cast<int>(p.get_int("stuck_cycles", 1, 100000, 30));
    c.terrain_feedback = p.get_bool("terrain_feedback", true);
    c.terrain_spread_m = p.get_double("terrain_spread_m", 0.0, 200.0, 10.0);
    c.terrain_spread_unit = p.get_bool("terrain_spread_unit", false);
    c.terrain_spread_min_probability =
        p.get_double("terrain_spread_min_probability", 0.0, 1.0, 0.8);
    c.terrain_avoid_sinkage_mm = p.get_double("terrain_avoid_sinkage_mm", 0.0, 1000.0, 5.0);
    c.hazard_backoff_s = p.get_double("hazard_backoff_s", 0.0, 60.0, 3.0);
    c.hazard_backoff_speed_m_s = p.get_double("hazard_backoff_speed_m_s", 0.0, 1.0, 0.1);
    c.hazard_block_radius_m = p.get_double("hazard_block_radius_m", 0.0, 10.0, 1.0);
    p.finish();
  }
  r.finish();
  c.gravity_m_s2 = world.gravity_m_s2;
  c.vehicle = vehicle_params_from_world(world);
  c.bekker = soil_table_from_world(world);
  c.geometry_file = world.geometry_file;
  return c;
}

PlannerNode::PlannerNode(const PlannerNodeConfig& cfg, MonotonicUs mono)
    : cfg_(cfg), mono_(std::move(mono)) {
  // Map.
  Dtm dtm;
  if (cfg_.dtm_path.empty()) {
    MarsTerrainParams mp;
    mp.seed = cfg_.synthetic_seed;
    const MarsTerrain t = generate_mars_scenario(mp);
    dtm = t.dtm;
    if (cfg_.goal_from_map) {
      cfg_.goal_m[0] = t.goal_m[0];
      cfg_.goal_m[1] = t.goal_m[1];
    }
  } else {
    try {
      dtm = load_dtm(cfg_.dtm_path);
    } catch (const std::exception& e) {
      throw core::ParamError(cfg_.dtm_source + ": " + e.what());
    }
  }
  try {
    if (!cfg_.materials_path.empty()) load_material_map(dtm, cfg_.materials_path);
  } catch (const std::exception& e) {
    throw core::ParamError(cfg_.materials_source + ": " + e.what());
  }
  grid_ = make_planning_grid(dtm, cfg_.downsample, cfg_.alpha_rad);
  prior_material_ = grid_.material;
  spread_mark_.assign(grid_.material.size(), -1);
  felt_mark_.assign(grid_.material.size(), 0);
  unit_queue_.assign(grid_.material.size(), 0);
  unit_visit_.assign(grid_.material.size(), 0);
  soft_obstacle_.assign(grid_.material.size(), 0);
  avoid_pending_.assign(grid_.material.size(), 0);
  clearance_ws_.reserve(grid_.rows, grid_.cols);  // obstacle changes in step(): no allocation
  if (!grid_.contains(cfg_.goal_m[0], cfg_.goal_m[1]))
    throw core::ParamError("planner: goal_m (" + std::to_string(cfg_.goal_m[0]) + ", " +
                           std::to_string(cfg_.goal_m[1]) + ") is off the map");
  if (grid_.obstacle[grid_.index(grid_.row_of(cfg_.goal_m[1]), grid_.col_of(cfg_.goal_m[0]))])
    throw core::ParamError("planner: goal_m is inside an obstacle");
  cfg_.local.resolution_m = dtm.resolution_m;
  cfg_.local.alpha_rad = cfg_.alpha_rad;
  // Vehicle and sinkage.
  const VehicleParams& v = cfg_.vehicle;
  kin_.sprocket_radius_m = v.sprocket_radius_m;
  kin_.track_gauge_m = v.track_gauge_m;
  kin_.gearbox_ratio = v.gearbox_ratio;
  kin_.slip_left = kin_.slip_right = cfg_.track_slip;
  kin_.max_sprocket_rad_s = cfg_.max_sprocket_rad_s;
  sinkage_ = make_suspension_sinkage_model(cfg_.bekker, cfg_.gravity_m_s2, cfg_.geometry_file);
  gplanner_ = std::make_unique<GlobalPlanner>(grid_.rows, grid_.cols);
  gplanner_->reserve_plan(cfg_.hapf, &plan_);  // (re)planning in step() allocates nothing
  gplanner_->reserve_plan(cfg_.hapf, &plan_alt_);
  pooled_.reserve(plan_.candidates.capacity() + plan_alt_.candidates.capacity() + 8);
  pooled_totals_.resize(pooled_.capacity());
  patch_ = std::make_unique<msgs::TerrainPatchDecoder>();
  // The local planner's own capacity, independent of the message's (publish_path decimates).
  local_ = std::make_unique<LocalPlanner>(cfg_.local, kLocalPathCapacity);
  if (cfg_.terrain_avoid_sinkage_mm > 0) local_->set_terrain_mask(&soft_obstacle_);
  gpath_.reserve(static_cast<size_t>(16) * (grid_.rows + grid_.cols) + 64);
  // Strings decoded/assigned in the loop get their capacity now (no allocation later).
  terrain_.class_name.reserve(256);
  terrain_.reason_detail.reserve(256);
  terrain_scratch_.class_name.reserve(256);
  terrain_scratch_.reason_detail.reserve(256);
  status_.reason_detail.reserve(256);
  odo_.detail.reserve(256);
  status_.state = planner_status_t::STATE_IDLE;
  status_.reason = planner_status_t::REASON_NO_POSE;
  status_.goal_m[0] = cfg_.goal_m[0];
  status_.goal_m[1] = cfg_.goal_m[1];
  status_.terrain_difficulty = terrain_class_t::DIFFICULTY_UNKNOWN;
  set_detail(status_, "waiting for POLIBOT_POSE");
}

PlannerNode::~PlannerNode() = default;

std::vector<std::string> PlannerNode::lcm_channels() const {
  return {kChPose, kChPatch, kChPatchDelta, kChTerrain, kChOdometry};
}

void PlannerNode::on_lcm(const char* ch, const uint8_t* data, int size, int64_t utime) {
  if (std::strcmp(ch, kChPose) == 0) {
    // Decode into a scratch copy, check, and only then apply: a rejected pose never touches the
    // live state.
    if (pose_scratch_.decode(data, 0, size) < 0) {
      ++n_decode_errors_;
      ++n_pose_rejected_decode_;
      return;
    }
    const pose_t& p = pose_scratch_;
    const bool finite = all_finite(p.position_m, 3, std::numeric_limits<double>::max()) &&
                        all_finite(p.rpy_rad, 3, std::numeric_limits<double>::max());
    if (!finite) {
      ++n_pose_rejected_nonfinite_;
      return;
    }
    if (!all_finite(p.position_m, 3, kMaxAbsPositionM) ||
        !all_finite(p.rpy_rad, 3, kMaxAbsAngleRad)) {
      ++n_pose_rejected_range_;
      return;
    }
    pose_ = pose_scratch_;
    pose_.rpy_rad[2] = wrap(pose_.rpy_rad[2]);
    have_pose_ = true;
    pose_rx_us_ = utime;
  } else if (std::strcmp(ch, kChOdometry) == 0) {
    // detail fits the reserved capacity; its length is checked first (a length of 0 made
    // lcm-gen's decode throw out of on_lcm, INT32_MIN read 2 GB beyond the buffer)
    if (size > 4096 || !core::status_detail_strings_ok(data, size) ||
        core::decode_lcm(odo_, data, size) < 0) {
      ++n_decode_errors_;
      return;
    }
    hazard_ = odo_.immobilized != 0;
    if (!hazard_) hazard_handled_ = false;
  } else if (msgs::TerrainPatchDecoder::is_patch_channel(ch)) {
    // A full patch or a delta (the decoder rebuilds the same full patch; a rejected delta is
    // counted per reason there and leaves the held patch as it was).
    if (!patch_->decode_channel(ch, data, size)) {
      ++n_decode_errors_;
      return;
    }
    patch_new_ = true;
  } else if (std::strcmp(ch, kChTerrain) == 0) {
    if (size > 4096 || !core::terrain_class_strings_ok(data, size) ||
        core::decode_lcm(terrain_scratch_, data, size) < 0) {
      ++n_decode_errors_;
      return;
    }
    if (!std::isfinite(terrain_scratch_.confidence)) {
      ++n_terrain_rejected_;
      return;
    }
    std::swap(terrain_, terrain_scratch_);  // string buffers swap: no allocation
    terrain_new_ = true;
  }
}

size_t PlannerNode::closest_global_index(double x, double y) const {
  size_t best = 0;
  double bd = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < gpath_.size(); ++i) {
    const double d = std::hypot(gpath_[i][0] - x, gpath_[i][1] - y);
    if (d < bd) {
      bd = d;
      best = i;
    }
  }
  return best;
}

PathMetrics PlannerNode::remaining_metrics() const {
  if (gpath_.size() < 2) return PathMetrics{};
  const size_t i0 =
      std::min(closest_global_index(pose_.position_m[0], pose_.position_m[1]), gpath_.size() - 2);
  return path_metrics(grid_, gpath_.data() + i0, gpath_.size() - i0, *sinkage_);
}

double PlannerNode::remaining_cost(const std::array<double, 4>& scale) const {
  if (gpath_.size() < 2) return 0;
  const PathMetrics m = remaining_metrics();
  // Weighted raw costs scaled by the candidate ranges of the plan (c1 rewards clearance).
  return -cfg_.hapf.weights[0] * m.min_clearance_m / scale[0] +
         cfg_.hapf.weights[1] * m.length_m / scale[1] +
         cfg_.hapf.weights[2] * m.mean_slope / scale[2] +
         cfg_.hapf.weights[3] * m.mean_sinkage_m / scale[3];
}

bool PlannerNode::hazard_reaction(int64_t now_us, double x, double y, double yaw, double& v,
                                  double& omega) {
  if (hazard_ && !hazard_handled_ && backoff_until_us_ < 0) {
    // Raised: the cells ahead (where the tracks dig in / push) become obstacles, the rover's own
    // cells stay free so the replan can start.
    hazard_handled_ = true;
    ++n_hazards_;
    backoff_until_us_ = now_us + static_cast<int64_t>(cfg_.hazard_backoff_s * 1e6);
    const double cx = x + std::cos(yaw) * cfg_.hazard_block_radius_m;
    const double cy = y + std::sin(yaw) * cfg_.hazard_block_radius_m;
    const double rad = cfg_.hazard_block_radius_m, keep = 0.6;
    const int r0 = grid_.row_of(cy), c0 = grid_.col_of(cx);
    const int n = static_cast<int>(std::ceil(rad / grid_.resolution_m));
    for (int r = r0 - n; r <= r0 + n; ++r)
      for (int c = c0 - n; c <= c0 + n; ++c) {
        if (!grid_.in_bounds(r, c)) continue;
        const double px = (c + 0.5) * grid_.resolution_m, py = (r + 0.5) * grid_.resolution_m;
        if (std::hypot(px - cx, py - cy) <= rad && std::hypot(px - x, py - y) > keep)
          grid_.obstacle[grid_.index(r, c)] = 1;
      }
    update_clearance(grid_, clearance_ws_);
    status_.reason = planner_status_t::REASON_NEW_OBSTACLE;
    set_detail(status_, "immobilized (track slip): backing off, replanning around");
  }
  if (backoff_until_us_ < 0) return false;
  if (now_us < backoff_until_us_) {
    v = -cfg_.hazard_backoff_speed_m_s;
    omega = 0.0;
    return true;
  }
  backoff_until_us_ = -1;
  last_replan_us_ = now_us;
  ++n_replans_;
  ++status_.n_replans;
  plan_global(x, y, planner_status_t::STATE_REPLANNING, planner_status_t::REASON_NEW_OBSTACLE);
  return false;
}

void PlannerNode::plan_global(double x, double y, int8_t state_while, int8_t reason) {
  status_.state = state_while;
  status_.reason = reason;
  const int64_t t0 = mono_ ? mono_() : 0;
  const double start[2] = {x, y};
  decision_detail_[0] = '\0';
  plan_avoid_or_cross(start);
  offer_keep_ = false;
  // Whatever asked for the plan (terrain, stuck local planner, hazard), an avoided sand region
  // that cuts the rover off from the goal is given back to cost and the plan tried once more.
  if (plan_.status == PlanStatus::kNoPath && undo_avoided_regions())
    gplanner_->plan(grid_, start, cfg_.goal_m, cfg_.hapf, *sinkage_, &plan_);
  status_.global_solve_ms = mono_ ? (mono_() - t0) / 1000.0 : 0.0;
  planned_ = true;
  if (plan_.status != PlanStatus::kOk) {
    status_.state = planner_status_t::STATE_NO_PATH;
    switch (plan_.status) {
      case PlanStatus::kNoPath:
        status_.reason = planner_status_t::REASON_GOAL_UNREACHABLE;
        break;
      case PlanStatus::kStartInObstacle:
        status_.reason = planner_status_t::REASON_START_IN_OBSTACLE;
        break;
      case PlanStatus::kGoalInObstacle:
        status_.reason = planner_status_t::REASON_GOAL_IN_OBSTACLE;
        break;
      case PlanStatus::kStartOffMap:
      case PlanStatus::kGoalOffMap:
        status_.reason = planner_status_t::REASON_OFF_MAP;
        break;
      default:
        status_.reason = planner_status_t::REASON_SOLVER_FAILED;
        break;
    }
    set_detail(status_, plan_.detail.c_str());
    gpath_.clear();
    global_dirty_ = true;
    return;
  }
  if (!kept_) {
    adopt_plan();
    plan_start_[0] = x;
    plan_start_[1] = y;
  }
  cost_at_plan_ = remaining_cost();
  local_->set_global(&grid_, gplanner_.get(), &gpath_, cfg_.goal_m, cfg_.hapf.phi_goal);
  status_.state = planner_status_t::STATE_DRIVING;
  status_.reason = reason;
  const char* what = reason == planner_status_t::REASON_NONE ? "planned"
                     : kept_                                 ? "replanned: kept the path"
                                                             : "replanned";
  if (plan_.escaped_m > 0) {  // the plan's detail says how far the start escaped
    char text[320];
    std::snprintf(text, sizeof text, "%s; %s", what, plan_.detail.c_str());
    set_detail(status_, text);
  } else {
    set_detail(status_, what);
  }
  global_dirty_ = true;
}

void PlannerNode::adopt_plan() {
  const CandidatePath& best = *plan_.best_path();
  // The shortened best candidate when the planner made one (hapf.shorten), else the candidate.
  const auto& follow = plan_.path();
  gpath_.assign(follow.begin(), follow.end());
  // Scales for the cost-rise test: the candidate set's ranges (as the normalization uses).
  double lo[4] = {1e300, 1e300, 1e300, 1e300}, hi[4] = {-1e300, -1e300, -1e300, -1e300};
  for (const auto& c : plan_.candidates) {
    if (!c.reached_goal) continue;
    const PathMetrics& m = c.scored_metrics();
    const double v[4] = {m.min_clearance_m, m.length_m, m.mean_slope, m.mean_sinkage_m};
    for (int k = 0; k < 4; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  }
  const PathMetrics& bm = best.scored_metrics();
  const double fallback[4] = {grid_.resolution_m, std::max(1.0, bm.length_m * 0.1), 0.05,
                              std::max(1e-4, bm.mean_sinkage_m)};
  for (int k = 0; k < 4; ++k) cost_scale_[k] = hi[k] - lo[k] > 1e-12 ? hi[k] - lo[k] : fallback[k];
  for (int k = 0; k < 4; ++k) status_.path_costs[k] = best.c[k];
  status_.path_total_cost = best.total;
}

bool PlannerNode::apply_terrain_class() {
  terrain_new_ = false;
  status_.terrain_difficulty = terrain_.difficulty;
  felt_detail_[0] = '\0';
  last_spread_ = 0;
  felt_sinkage_mm_ = 0;
  if (!cfg_.terrain_feedback) return false;
  const int mat = material_of(terrain_);
  if (mat == kMaterialUnknown) return true;  // nothing written; the cost is still re-checked
  const double x = pose_.position_m[0], y = pose_.position_m[1];
  const int prior = prior_material_[grid_.index(grid_.row_of(y), grid_.col_of(x))];
  paint_felt_corridor(mat);
  const int spread = last_spread_ = spread_felt_class(mat);
  // class -> soil (the world's table) -> sinkage (the suspension's service), level ground
  const double z_mm = felt_sinkage_mm_ = 1e3 * sinkage_->sinkage_m(0.0, 0.0, mat);
  std::snprintf(felt_detail_, sizeof felt_detail_,
                "terrain: %s felt at (%.1f, %.1f) (sinkage %.1f mm), map said %s, %d cells spread",
                material_name(mat), x, y, z_mm, material_name(prior), spread);
  return true;
}

void PlannerNode::paint_felt_corridor(int mat) {
  // Cells under the rover and in the patch ahead take the felt material.
  const double x = pose_.position_m[0], y = pose_.position_m[1], yaw = pose_.rpy_rad[2];
  const double res = grid_.resolution_m;
  const int k =
      static_cast<int>(std::ceil((cfg_.terrain_ahead_m + cfg_.terrain_radius_m) / res)) + 1;
  const int r0 = grid_.row_of(y), c0 = grid_.col_of(x);
  for (int r = std::max(0, r0 - k); r <= std::min(grid_.rows - 1, r0 + k); ++r)
    for (int c = std::max(0, c0 - k); c <= std::min(grid_.cols - 1, c0 + k); ++c) {
      const double cx = (c + 0.5) * res - x, cy = (r + 0.5) * res - y;
      // distance from the segment rover -> rover + ahead along the heading
      const double along =
          std::clamp(cx * std::cos(yaw) + cy * std::sin(yaw), 0.0, cfg_.terrain_ahead_m);
      const double dx = cx - along * std::cos(yaw), dy = cy - along * std::sin(yaw);
      if (std::hypot(dx, dy) <= cfg_.terrain_radius_m) {
        grid_.material[grid_.index(r, c)] = static_cast<int8_t>(mat);
        felt_mark_[grid_.index(r, c)] = 1;
        ++n_cells_felt_;
      }
    }
}

int PlannerNode::spread_felt_class(int mat) {
  // The region the class applies to (see the header): only a confident filtered class that is
  // softer than the prior map under the rover spreads, and it only softens cells.
  const double x = pose_.position_m[0], y = pose_.position_m[1];
  const int r0 = grid_.row_of(y), c0 = grid_.col_of(x);
  const int prior = prior_material_[grid_.index(r0, c0)];
  // Inside a region a class already spread to, the felt class is no news: no new region.
  if (cfg_.terrain_spread_m <= 0 || filtered_material_of(terrain_) != mat ||
      !(terrain_.filtered_probability >= cfg_.terrain_spread_min_probability) || prior < 0 ||
      mat <= prior || spread_mark_[grid_.index(r0, c0)] >= mat)
    return 0;
  const int k = static_cast<int>(std::ceil(cfg_.terrain_spread_m / grid_.resolution_m)) + 1;
  const int n_region = spread_region(r0, c0, k);
  int n = 0;
  for (int q = 0; q < n_region; ++q) {
    const size_t i = static_cast<size_t>(unit_queue_[q]);
    spread_mark_[i] = std::max<int8_t>(spread_mark_[i], static_cast<int8_t>(mat));
    int8_t& m = grid_.material[i];
    if (m < 0 || m >= mat || felt_mark_[i]) continue;  // what was felt beats what is inferred
    m = static_cast<int8_t>(mat);
    ++n;
  }
  n_cells_spread_ += n;
  if (n > 0) avoid_spread_region(mat, r0, c0, k);
  return n;
}

int PlannerNode::spread_region(int r0, int c0, int k) {
  // The disk of terrain_spread_m around the rover, or (terrain_spread_unit) the part of it that
  // is the rover's prior material unit: a 4-connected flood fill over cells of the same prior
  // material, breadth first through the reserved queue (no allocation; each cell enters once).
  const double x = pose_.position_m[0], y = pose_.position_m[1];
  const double res = grid_.resolution_m, rad = cfg_.terrain_spread_m;
  auto inside = [&](int r, int c) {
    return std::hypot((c + 0.5) * res - x, (r + 0.5) * res - y) <= rad;
  };
  int n = 0;
  if (!cfg_.terrain_spread_unit) {
    for (int r = std::max(0, r0 - k); r <= std::min(grid_.rows - 1, r0 + k); ++r)
      for (int c = std::max(0, c0 - k); c <= std::min(grid_.cols - 1, c0 + k); ++c)
        if (inside(r, c)) unit_queue_[n++] = static_cast<int32_t>(grid_.index(r, c));
    return n;
  }
  if (++unit_stamp_ == 0) {  // the stamps wrapped: clear once every 2^32 fills
    std::fill(unit_visit_.begin(), unit_visit_.end(), 0u);
    unit_stamp_ = 1;
  }
  const int8_t unit = prior_material_[grid_.index(r0, c0)];
  unit_queue_[n++] = static_cast<int32_t>(grid_.index(r0, c0));
  unit_visit_[grid_.index(r0, c0)] = unit_stamp_;
  constexpr int kDr[4] = {1, -1, 0, 0}, kDc[4] = {0, 0, 1, -1};
  for (int head = 0; head < n; ++head) {
    const int r = unit_queue_[head] / grid_.cols, c = unit_queue_[head] % grid_.cols;
    for (int d = 0; d < 4; ++d) {
      const int rr = r + kDr[d], cc = c + kDc[d];
      if (rr < 0 || cc < 0 || rr >= grid_.rows || cc >= grid_.cols || !inside(rr, cc)) continue;
      const size_t j = grid_.index(rr, cc);
      if (unit_visit_[j] == unit_stamp_ || prior_material_[j] != unit) continue;
      unit_visit_[j] = unit_stamp_;
      unit_queue_[n++] = static_cast<int32_t>(j);
    }
  }
  return n;
}

void PlannerNode::avoid_spread_region(int mat, int r0, int c0, int k) {
  // Only marks the candidates: whether they are avoided or crossed is decided at the next plan
  // (plan_avoid_or_cross), with the rover where it is then.
  if (!(cfg_.terrain_avoid_sinkage_mm > 0) ||
      1e3 * sinkage_->sinkage_m(0.0, 0.0, mat) < cfg_.terrain_avoid_sinkage_mm)
    return;
  for (int r = std::max(0, r0 - k); r <= std::min(grid_.rows - 1, r0 + k); ++r)
    for (int c = std::max(0, c0 - k); c <= std::min(grid_.cols - 1, c0 + k); ++c) {
      const size_t i = grid_.index(r, c);
      if (spread_mark_[i] != mat || felt_mark_[i] || grid_.obstacle[i] || avoid_pending_[i])
        continue;
      avoid_pending_[i] = 1;
      ++n_pending_cells_;
    }
}

int PlannerNode::mark_pending_obstacles() {
  const double x = pose_.position_m[0], y = pose_.position_m[1], res = grid_.resolution_m;
  constexpr double kKeepM = 2.0;  // around the rover (the replan starts there) and the goal
  int n = 0;
  for (int r = 0; r < grid_.rows; ++r)
    for (int c = 0; c < grid_.cols; ++c) {
      const size_t i = grid_.index(r, c);
      if (!avoid_pending_[i]) continue;
      avoid_pending_[i] = 0;
      const double px = (c + 0.5) * res, py = (r + 0.5) * res;
      if (felt_mark_[i] || grid_.obstacle[i] || std::hypot(px - x, py - y) <= kKeepM ||
          std::hypot(px - cfg_.goal_m[0], py - cfg_.goal_m[1]) <= kKeepM)
        continue;
      grid_.obstacle[i] = 1;
      soft_obstacle_[i] = 2;
      ++n;
    }
  n_pending_cells_ = 0;
  return n;
}

void PlannerNode::set_tentative_obstacles(bool on) {
  for (size_t i = 0; i < soft_obstacle_.size(); ++i)
    if (soft_obstacle_[i] == 2) grid_.obstacle[i] = on ? 1 : 0;
  update_clearance(grid_, clearance_ws_);
}

void PlannerNode::settle_tentative(bool avoid) {
  for (size_t i = 0; i < soft_obstacle_.size(); ++i)
    if (soft_obstacle_[i] == 2) soft_obstacle_[i] = avoid ? 1 : 0;
}

PlannerNode::Choice PlannerNode::choose_pooled(bool with_avoid) {
  // The rule of the header: the goal-reaching candidates of the avoiding plan, of the crossing plan
  // and the path being followed as one set, every metric on the crossing map (the grid's state
  // now: the tentative obstacles are off).
  // Every option's L includes the length its first turn costs (realign_length_m): Eq. 3.55 scores
  // paths as if the rover already stood on them, and a new path a few tenths of a metre
  // "shorter" that starts behind the rover would cost a turn on the spot the old one does not.
  pooled_.clear();
  if (with_avoid)
    for (const auto& c : plan_alt_.candidates)
      if (c.reached_goal && pooled_.size() + 1 < pooled_.capacity()) {
        pooled_.push_back(path_metrics(grid_, c.path(), *sinkage_));
        pooled_.back().length_m += realign_length_m(c.path().data(), c.path().size());
      }
  const size_t n_avoid = pooled_.size();
  for (const auto& c : plan_.candidates)
    if (c.reached_goal && pooled_.size() + 1 < pooled_.capacity()) {
      pooled_.push_back(c.scored_metrics());
      pooled_.back().length_m += realign_length_m(c.path().data(), c.path().size());
    }
  const size_t n_cross = pooled_.size() - n_avoid;
  if (offer_keep_) {
    const size_t i0 =
        std::min(closest_global_index(pose_.position_m[0], pose_.position_m[1]), gpath_.size() - 2);
    pooled_.push_back(keep_metrics_);
    pooled_.back().length_m += realign_length_m(gpath_.data() + i0, gpath_.size() - i0);
  }
  const int n = static_cast<int>(pooled_.size());
  best_of_pooled(pooled_.data(), n, cfg_.hapf.weights, pooled_totals_.data());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double t[3] = {kInf, kInf, kInf};  // best total of: avoiding, crossing, kept
  for (int i = 0; i < n; ++i) {
    const size_t u = static_cast<size_t>(i);
    const int g = u < n_avoid ? 0 : u < n_avoid + n_cross ? 1 : 2;
    t[g] = std::min(t[g], pooled_totals_[i]);
  }
  // Ties go to the least change: keep, then cross, then avoid (no detour for nothing).
  const Choice ch = t[0] < std::min(t[1], t[2]) ? Choice::kAvoid
                    : t[2] <= t[1]              ? Choice::kKeep
                                                : Choice::kCross;
  static const char* const kWon[] = {"avoided", "crossed", "kept the path"};
  const size_t used = std::strlen(decision_detail_);
  std::snprintf(decision_detail_ + used, sizeof decision_detail_ - used,
                "avoid %.3f, cross %.3f, keep %.3f: %s", t[0], t[1], t[2],
                kWon[static_cast<int>(ch)]);
  return ch;
}

double PlannerNode::realign_length_m(const std::array<double, 2>* pts, size_t n) const {
  // The heading error to pursue()'s aim point, the rover where it is (kinematics.hpp).
  PursuitTurn p;
  p.lookahead_m = cfg_.pursuit_lookahead_m;
  p.turn_in_place_rad = cfg_.turn_in_place_rad;
  p.max_yaw_rate_rad_s = cfg_.max_yaw_rate_rad_s;
  p.max_speed_m_s = cfg_.max_speed_m_s;
  return planner::realign_length_m(pts, n, pose_.position_m[0], pose_.position_m[1],
                                   pose_.rpy_rad[2], p);
}

void PlannerNode::plan_avoid_or_cross(const double start[2]) {
  const int n = mark_pending_obstacles();  // 0: no candidate cells, a plain (re)plan
  if (n > 0) {
    update_clearance(grid_, clearance_ws_);
    gplanner_->plan(grid_, start, cfg_.goal_m, cfg_.hapf, *sinkage_, &plan_alt_);  // avoiding
    set_tentative_obstacles(false);
    if (plan_alt_.status != PlanStatus::kOk)
      std::snprintf(decision_detail_, sizeof decision_detail_, "avoiding %s; ",
                    plan_status_name(plan_alt_.status));
  }
  gplanner_->plan(grid_, start, cfg_.goal_m, cfg_.hapf, *sinkage_, &plan_);  // crossing
  const bool avoid_ok = n > 0 && plan_alt_.status == PlanStatus::kOk;
  Choice ch = Choice::kCross;
  if (plan_.status != PlanStatus::kOk)
    ch = avoid_ok ? Choice::kAvoid : Choice::kCross;  // (more obstacles: not expected to help)
  else if (avoid_ok || offer_keep_)
    ch = choose_pooled(avoid_ok);
  kept_ = ch == Choice::kKeep;
  if (kept_) {
    // Keeping means keeping the field too: solved again from the followed plan's start, so the
    // local planner goes on in the field it had (same obstacles: the tentative ones are off).
    gplanner_->plan(grid_, plan_start_, cfg_.goal_m, cfg_.hapf, *sinkage_, &plan_);
    if (plan_.status != PlanStatus::kOk) {  // (not expected) then the new crossing plan
      gplanner_->plan(grid_, start, cfg_.goal_m, cfg_.hapf, *sinkage_, &plan_);
      kept_ = false;
    }
  }
  if (ch == Choice::kAvoid) {
    // Solved again so that the planner's last field (the local planner samples it) is the
    // avoiding one; same map, same inputs: the same plan as plan_alt_.
    set_tentative_obstacles(true);
    settle_tentative(true);
    gplanner_->plan(grid_, start, cfg_.goal_m, cfg_.hapf, *sinkage_, &plan_);
    n_cells_avoided_ += n;
    ++n_decisions_avoid_;
  } else if (n > 0) {
    settle_tentative(false);
    ++n_decisions_cross_;  // crossed with the new plan or with the kept one
  }
}

bool PlannerNode::undo_avoided_regions() {
  // The avoided regions cut the rover off from the goal (e.g. sand felt right at the start, or two
  // regions that close a corridor between them): they stay a cost (softened material) but are no
  // longer obstacles. Every region, not only the last: an older one may be the one that encloses.
  if (n_cells_avoided_ <= 0) return false;
  for (size_t i = 0; i < soft_obstacle_.size(); ++i) {
    if (soft_obstacle_[i] == 0) continue;
    soft_obstacle_[i] = 0;
    grid_.obstacle[i] = 0;
  }
  update_clearance(grid_, clearance_ws_);
  n_cells_avoided_ = 0;
  ++n_regions_undone_;
  return true;
}

void PlannerNode::command(double v, double omega, bool enable, int8_t mode, int64_t now_us,
                          core::NodeOutputs& out) {
  const TrackSpeeds t = track_speeds(kin_, mode == drive_command_t::MODE_STOP ? 0.0 : v,
                                     mode == drive_command_t::MODE_STOP ? 0.0 : omega);
  drive_.utime = now_us;
  drive_.v_m_s = t.v_m_s;
  drive_.omega_rad_s = t.omega_rad_s;
  drive_.sprocket_speed_rad_s[0] = t.sprocket_rad_s[0];
  drive_.sprocket_speed_rad_s[1] = t.sprocket_rad_s[1];
  drive_.enable = enable;
  drive_.mode = mode;
  out.lcm.publish(kChDrive, drive_);
  can::MotorCommand mc{};
  mc.speed_target_rad_s[0] = t.sprocket_rad_s[0];
  mc.speed_target_rad_s[1] = t.sprocket_rad_s[1];
  mc.enable = enable;
  mc.mode = mode == drive_command_t::MODE_STOP ? can::kModeStop : can::kModeSpeed;
  can::CanFrame f{};
  if (!encoder_.encode(mc, f)) {
    ++n_can_fail_;
  } else {
    f.timestamp_us = now_us;
    if (!out.can.send(f)) ++n_can_fail_;
  }
  status_.commanded_v_m_s = t.v_m_s;
  status_.commanded_omega_rad_s = t.omega_rad_s;
}

void PlannerNode::publish_path(const char* ch, const std::vector<std::array<double, 2>>& pts,
                               int8_t kind, double cost, int64_t now_us, core::NodeOutputs& out) {
  path_msg_.utime = now_us;
  path_msg_.kind = kind;
  const size_t n = pts.size();
  const size_t m = std::min<size_t>(n, path_t::MAX_POINTS);
  double len = 0;
  for (size_t i = 0; i + 1 < n; ++i)
    len += std::hypot(pts[i + 1][0] - pts[i][0], pts[i + 1][1] - pts[i][1]);
  for (size_t j = 0; j < m; ++j) {
    // Evenly decimated, last point kept.
    const size_t i = m > 1 ? j * (n - 1) / (m - 1) : 0;
    path_msg_.x_m[j] = static_cast<float>(pts[i][0]);
    path_msg_.y_m[j] = static_cast<float>(pts[i][1]);
  }
  path_msg_.n_points = static_cast<int16_t>(m);
  path_msg_.length_m = len;
  path_msg_.cost = cost;
  out.lcm.publish(ch, path_msg_);
}

// One 10 Hz step, top to bottom: read the inputs (pose freshness), compute (plan, react, follow),
// publish (paths, drive command, status), record timing. Each phase is a function below.
void PlannerNode::step(int64_t now_us, core::NodeOutputs& out) {
  ++n_steps_;
  const int64_t t0 = mono_ ? mono_() : 0;
  status_.utime = now_us;
  const StepInput in = read_inputs(now_us);
  StepMotion m;
  compute(now_us, in, m);
  publish_outputs(now_us, m, out);
  record_timing(t0);
  out.lcm.publish(kChStatus, status_);
}

PlannerNode::StepInput PlannerNode::read_inputs(int64_t now_us) const {
  StepInput in;
  in.pose_fresh =
      have_pose_ && now_us - pose_rx_us_ <= static_cast<int64_t>(cfg_.pose_timeout_s * 1e6);
  in.x = pose_.position_m[0];
  in.y = pose_.position_m[1];
  in.yaw = pose_.rpy_rad[2];
  return in;
}

bool PlannerNode::replan_interval_elapsed(int64_t now_us) const {
  return now_us - last_replan_us_ >= static_cast<int64_t>(cfg_.replan_min_interval_s * 1e6);
}

void PlannerNode::compute(int64_t now_us, const StepInput& in, StepMotion& m) {
  if (!in.pose_fresh) {
    on_pose_missing();
  } else if (!grid_.contains(in.x, in.y)) {
    on_pose_off_map();
  } else if (!planned_) {
    plan_global(in.x, in.y, planner_status_t::STATE_PLANNING, planner_status_t::REASON_NONE);
  } else if (status_.state == planner_status_t::STATE_NO_PATH && retry_may_help() &&
             replan_interval_elapsed(now_us)) {
    // A start-dependent failure (start in an obstacle after pose noise, solver failure) can clear
    // when the rover or the map changes: retry at the replanning interval.
    last_replan_us_ = now_us;
    ++n_no_path_retries_;
    plan_global(in.x, in.y, planner_status_t::STATE_PLANNING, planner_status_t::REASON_NONE);
  } else if (status_.state == planner_status_t::STATE_DRIVING ||
             status_.state == planner_status_t::STATE_REPLANNING) {
    drive_phase(now_us, in, m);
  }
  if (in.pose_fresh)
    status_.distance_to_goal_m = std::hypot(cfg_.goal_m[0] - in.x, cfg_.goal_m[1] - in.y);
}

void PlannerNode::on_pose_missing() {
  if (have_pose_) ++n_stale_pose_;
  if (status_.state == planner_status_t::STATE_DRIVING ||
      status_.state == planner_status_t::STATE_IDLE) {
    status_.reason = planner_status_t::REASON_NO_POSE;
    set_detail(status_, have_pose_ ? "pose is stale" : "waiting for POLIBOT_POSE");
  }
}

void PlannerNode::on_pose_off_map() {
  // Off the map: nothing to plan from. Say so and plan as soon as a pose on the map arrives.
  ++n_pose_off_map_;
  if (status_.state != planner_status_t::STATE_GOAL_REACHED) {
    status_.state = planner_status_t::STATE_NO_PATH;
    status_.reason = planner_status_t::REASON_OFF_MAP;
    set_detail(status_, "pose is off the map");
    planned_ = false;
  }
}

void PlannerNode::drive_phase(int64_t now_us, const StepInput& in, StepMotion& m) {
  status_.state = planner_status_t::STATE_DRIVING;
  if (hazard_reaction(now_us, in.x, in.y, in.yaw, m.v, m.omega)) {
    m.drive = true;
  } else if (terrain_new_) {
    terrain_replan(now_us, in.x, in.y);
  }
  const double dgoal = std::hypot(cfg_.goal_m[0] - in.x, cfg_.goal_m[1] - in.y);
  if (m.drive) {
    // backing off (hazard_reaction)
  } else if (dgoal <= cfg_.goal_tolerance_m) {
    status_.state = planner_status_t::STATE_GOAL_REACHED;
    status_.reason = planner_status_t::REASON_NONE;
    set_detail(status_, "goal reached");
  } else if (status_.state != planner_status_t::STATE_NO_PATH) {
    follow_local(now_us, in, dgoal, m);
  }
  status_.distance_to_goal_m = dgoal;
}

void PlannerNode::terrain_replan(int64_t now_us, double x, double y) {
  const double pre = cfg_.terrain_feedback ? remaining_cost() : 0.0;
  if (!apply_terrain_class()) return;
  const double now_cost = remaining_cost();
  // A map error on the path: the spread softened cells the remaining path crosses. Eq. 3.61 is a
  // mean over the whole path, so 10 m of sand on 130 m moves the normalized cost by a few
  // hundredths, far below the threshold: the error itself is the replan reason (kept until the
  // replan). Only for a class that sinks at least terrain_avoid_sinkage_mm (when set): what sinks
  // less is by that parameter not worth leading the field around, so it is no reason for a detour
  // either. It stays in c4 of every later plan, and the cost-rise threshold still applies; a
  // replan for it could only re-rank by c4, whose normalization over the candidates' range gives
  // gravel's 1.7 mm the full weight w4 (measured: a 45 m loop near the goal, README).
  const bool worth_avoiding =
      !(cfg_.terrain_avoid_sinkage_mm > 0) || felt_sinkage_mm_ >= cfg_.terrain_avoid_sinkage_mm;
  if (last_spread_ > 0 && worth_avoiding && now_cost > pre + 1e-9 && !map_error_pending_) {
    map_error_pending_ = true;
    cost_before_error_ = pre;
  }
  const bool rise = now_cost - cost_at_plan_ > cfg_.replan_cost_threshold;
  if (replan_interval_elapsed(now_us) && (rise || map_error_pending_)) {
    const double before = map_error_pending_ ? cost_before_error_ : cost_at_plan_;
    const std::array<double, 4> old_scale = cost_scale_;
    map_error_pending_ = false;
    last_replan_us_ = now_us;
    ++n_replans_;
    ++status_.n_replans;
    ++n_terrain_replans_;
    // The path being followed is a candidate too (the map changed, it did not become blocked):
    // kept when no new path is cheaper (header: avoid or cross).
    keep_metrics_ = remaining_metrics();
    offer_keep_ = gpath_.size() >= 2;
    plan_global(x, y, planner_status_t::STATE_REPLANNING, planner_status_t::REASON_COST_INCREASE);
    if (status_.state == planner_status_t::STATE_DRIVING) {
      status_.state = planner_status_t::STATE_REPLANNING;
      // The cost change, all with the replaced plan's scales (comparable numbers).
      char d[400];  // set_detail keeps what fits the reserved 256
      std::snprintf(d, sizeof d,
                    "%s: remaining cost %.3f -> %.3f (%+.3f), new path %.3f; replanned%s%s%s",
                    felt_detail_[0] ? felt_detail_ : "terrain", before, now_cost, now_cost - before,
                    remaining_cost(old_scale), decision_detail_[0] ? " (" : "", decision_detail_,
                    decision_detail_[0] ? ")" : "");
      set_detail(status_, d);
    }
  }
}

void PlannerNode::ingest_new_patch(double x, double y) {
  if (!patch_new_) return;
  local_->place(x, y);
  local_->ingest_patch(patch_->view());
  patch_new_ = false;
}

void PlannerNode::follow_local(int64_t now_us, const StepInput& in, double dgoal, StepMotion& m) {
  ingest_new_patch(in.x, in.y);
  const int64_t tl = mono_ ? mono_() : 0;
  const LocalCycleResult lr = local_->cycle(in.x, in.y);
  last_local_ = lr;
  status_.local_cycle_us = mono_ ? static_cast<double>(mono_() - tl) : 0.0;
  status_.local_iterations = lr.iterations;
  status_.n_local_obstacles = lr.new_obstacle_cells;
  if (!lr.ok) ++n_local_fail_;
  stuck_ = lr.ok ? 0 : stuck_ + 1;
  pursue(lr.ok, in, dgoal, m);
  if (stuck_ >= cfg_.stuck_cycles_replan && replan_interval_elapsed(now_us)) {
    stuck_ = 0;
    last_replan_us_ = now_us;
    ++n_replans_;
    ++status_.n_replans;
    plan_global(in.x, in.y, planner_status_t::STATE_REPLANNING,
                planner_status_t::REASON_NEW_OBSTACLE);
  }
  status_.path_remaining_m = global_remaining_length(in.x, in.y);
  m.publish_local = true;
}

void PlannerNode::pursue(bool local_ok, const StepInput& in, double dgoal, StepMotion& m) {
  // Pursuit point: on the local path, else on the global path.
  const std::vector<std::array<double, 2>>& follow = local_ok ? local_->path() : gpath_;
  size_t i = local_ok ? 0 : closest_global_index(in.x, in.y);
  double acc = 0;
  while (i + 1 < follow.size() && acc < cfg_.pursuit_lookahead_m) {
    acc += std::hypot(follow[i + 1][0] - follow[i][0], follow[i + 1][1] - follow[i][1]);
    ++i;
  }
  if (follow.empty()) return;
  const double tx = follow[i][0], ty = follow[i][1];
  const double e = wrap(std::atan2(ty - in.y, tx - in.x) - in.yaw);
  if (std::fabs(e) > cfg_.turn_in_place_rad) {
    m.v = 0;  // motion primitive: turn on the spot
    m.omega = std::copysign(cfg_.max_yaw_rate_rad_s, e);
  } else {
    m.omega = std::clamp(cfg_.yaw_gain * e, -cfg_.max_yaw_rate_rad_s, cfg_.max_yaw_rate_rad_s);
    const double slow = cfg_.slow_down_m > 0 ? std::min(1.0, dgoal / cfg_.slow_down_m) : 1.0;
    m.v = cfg_.max_speed_m_s * std::cos(e) * std::max(0.2, slow);
  }
  m.drive = true;
}

double PlannerNode::global_remaining_length(double x, double y) const {
  // Remaining length along the global path from its point closest to the rover.
  const size_t gi = closest_global_index(x, y);
  double rem = 0;
  for (size_t k = gi; k + 1 < gpath_.size(); ++k)
    rem += std::hypot(gpath_[k + 1][0] - gpath_[k][0], gpath_[k + 1][1] - gpath_[k][1]);
  return rem;
}

void PlannerNode::publish_outputs(int64_t now_us, const StepMotion& m, core::NodeOutputs& out) {
  if (m.publish_local)
    publish_path(kChLocal, local_->path(), path_t::KIND_LOCAL, status_.path_total_cost, now_us,
                 out);
  // On change, and again every second so late joiners (lcm-spy, a restarted process) see it.
  if (global_dirty_ || (!gpath_.empty() && n_steps_ % 10 == 0)) {
    publish_path(kChGlobal, gpath_, path_t::KIND_GLOBAL, status_.path_total_cost, now_us, out);
    global_dirty_ = false;
  }
  if (m.drive)
    command(m.v, m.omega, true, drive_command_t::MODE_SPEED, now_us, out);
  else
    command(0, 0, status_.state != planner_status_t::STATE_IDLE, drive_command_t::MODE_STOP, now_us,
            out);
}

void PlannerNode::record_timing(int64_t t0) {
  if (mono_ && status_.local_cycle_us <= 0)
    status_.local_cycle_us = static_cast<double>(mono_() - t0);
}

bool PlannerNode::retry_may_help() const {
  return status_.reason == planner_status_t::REASON_START_IN_OBSTACLE ||
         status_.reason == planner_status_t::REASON_SOLVER_FAILED ||
         status_.reason == planner_status_t::REASON_OFF_MAP;
}

const char* PlannerNode::health_problem() const {
  if (status_.state != planner_status_t::STATE_NO_PATH) return nullptr;
  std::snprintf(problem_, sizeof problem_, "NO_PATH: %s", status_.reason_detail.c_str());
  return problem_;
}

int PlannerNode::counters(core::Counter* out, int max) const {
  const core::Counter all[] = {{"steps", n_steps_},
                               {"lcm_decode_errors", n_decode_errors_},
                               {"pose_rejected_decode", n_pose_rejected_decode_},
                               {"pose_rejected_nonfinite", n_pose_rejected_nonfinite_},
                               {"pose_rejected_range", n_pose_rejected_range_},
                               {"pose_off_map_steps", n_pose_off_map_},
                               {"no_path_retries", n_no_path_retries_},
                               {"terrain_rejected", n_terrain_rejected_},
                               {"patch_cells_sanitized", patch_->cells_sanitized()},
                               {"can_send_failures", n_can_fail_},
                               {"stale_pose_steps", n_stale_pose_},
                               {"replans", n_replans_},
                               {"local_no_path_cycles", n_local_fail_},
                               {"immobilization_hazards", n_hazards_},
                               {"terrain_cells_felt", n_cells_felt_},
                               {"terrain_cells_spread", n_cells_spread_},
                               {"terrain_replans", n_terrain_replans_},
                               {"terrain_cells_avoided", n_cells_avoided_},
                               {"terrain_regions_undone", n_regions_undone_},
                               {"terrain_decisions_avoid", n_decisions_avoid_},
                               {"terrain_decisions_cross", n_decisions_cross_}};
  int n = std::min<int>(max, static_cast<int>(sizeof(all) / sizeof(all[0])));
  for (int i = 0; i < n; ++i) out[i] = all[i];
  // The delta path of the patch decoder: applied, and rejected per reason.
  for (int i = 0; i < msgs::TerrainPatchDecoder::kNumDeltaCounters && n < max; ++i)
    out[n++] = {msgs::TerrainPatchDecoder::delta_counter_name(i), patch_->delta_counter_value(i)};
  return n;
}

}  // namespace polibot::planner
