#pragma once
// The onboard planner process's Node (library polibot_planner_node): global HAPF plan at start and
// on replanning, local rolling-grid planning every step (10 Hz), drive commands over CAN.
//
// Inputs: POLIBOT_POSE (pose_t), POLIBOT_TERRAIN_PATCH (terrain_patch_t) and
// POLIBOT_TERRAIN_PATCH_DELTA (terrain_patch_delta_t; both through msgs::TerrainPatchDecoder),
// POLIBOT_TERRAIN (terrain_class_t). Outputs: POLIBOT_PLANNER_STATUS, POLIBOT_PATH_GLOBAL
// (on change), POLIBOT_PATH_LOCAL, POLIBOT_DRIVE_COMMAND, and CAN MOTOR_CMD (0x100) every step.
// States: IDLE (no pose yet) -> PLANNING -> DRIVING <-> REPLANNING -> GOAL_REACHED, or NO_PATH
// with a reason (goal unreachable, start/goal in an obstacle or off the map, solver failure).
// Terrain feedback (thesis §4.3, issue 19; replan.terrain_feedback, on by default): a terrain class
// from polibot-proprio is mapped to a material (its soil parameters: the world's soil table), which
// the sinkage service turns into the sinkage of cost c4 (Eq. 3.61). The class is written into
//  - the felt cells: under the rover and terrain_ahead_m ahead, terrain_radius_m wide;
//  - the region it applies to: when the temporal filter's class (posterior >=
//    terrain_spread_min_probability) disagrees with the prior material map under the rover, the map
//    is taken to be wrong around there. The region: every cell within terrain_spread_m of the rover
//    (the disk, default; 10 m: about half a material unit of the synthetic map, value noise on a
//    25 m lattice, bounded, so one misclassified stretch repaints at most π·10² m²), or, with
//    replan.terrain_spread_unit, the prior map's material unit under the rover: the cells
//    4-connected to it through cells of the same prior material, within terrain_spread_m. That is
//    for a prior map whose units are drawn boundaries (imagery draws a unit's boundary better than
//    it names its material, so a unit found wrong at one point is wrong throughout); the synthetic
//    map's units are noise, not boundaries. Either way only cells firmer than the felt class take
//    it, felt cells excepted (the firm track the rover came by stays firm: the way back out is
//    known) (softening only: believing firm ground that is soft can bog the rover down, the
//    converse costs a detour). A class felt inside a region it already spread to is no news (no
//    new region); driving on extends it where the class keeps being felt. Measured (README "When
//    the map is wrong"): on climb_hidden_sand, whose planner file sets the unit at 80 m, only that
//    makes feedback pay; the disk (10, 40, 80 m) and the unit at 10 or 40 m do not.
// With terrain_avoid_sinkage_mm > 0, spread cells whose class sinks at least that much (the
// sinkage service, level ground) are candidates for avoidance: at the next global plan (whatever
// asked for it) the planner decides, with its own cost function, whether to avoid or to cross
// them (issue 19: a long detour around terrain that is cheap to cross loses time and energy):
//  - the avoiding plan: the candidate cells (except felt cells and 2 m around the rover and the
//    goal) are obstacles of the global field, which then leads around the region (back out along
//    the felt track when inside), where c4 alone only re-ranks the N streamlines of an
//    obstacle-only field (all of which may cross the region);
//  - the crossing plan: the same map without those obstacles (the region is softened material,
//    a cost: c4 of Eq. 3.61 with the felt class's sinkage);
//  - on a terrain replan, the path being followed (from the rover on) is a third option: the map
//    changed under it, it did not become blocked, and a new plan's streamlines start along the
//    N fixed headings (turns on the spot, a different route) even where the old path was as good;
//  - rule: the candidates of both plans that reach the goal and the followed path are scored as
//    ONE candidate set (best_of_pooled: c1..c4 of Eqs. 3.58-3.61 normalized over the union, the
//    weights of Eq. 3.55), every metric measured on the crossing map (the region is soft ground,
//    not rock: no clearance penalty for passing near it). The option holding the cheapest path
//    wins; ties go to the least change (keep, cross, avoid). An avoiding plan that does not reach
//    the goal loses. Avoided cells become obstacles of the global field and of the local window
//    (LocalPlanner::set_terrain_mask); crossed ones stay a cost. The status detail says which
//    won and the three best totals. The same keep-or-replan rule applies to every terrain
//    replan, also without candidate cells (a felt class that only changes the cost). A kept
//    path keeps its field too (solved again from that plan's start, for the local planner).
//    Up to four global solves in one step; lockstep runs do not see the time, live runs do.
// When avoided regions leave the goal unreachable (felt right at the start, say), whichever replan
// found it (terrain, stuck local planner, immobilization), every region is undone at once: they
// stay softened material (a cost) but not obstacles, and the plan is made again.
// The planner replans (at most every min_interval_s) when the spread softened cells of the
// remaining path (the map is wrong where the rover is going: c4 of Eq. 3.61 is a path mean, a local
// patch hardly moves it), or when the weighted cost of the remaining path rises by more than the
// threshold (normalized like Eqs. 3.58-3.61 with the candidate set's ranges); the status detail
// says what was felt where and the cost change: "remaining cost A -> B, new path C" (all three
// with the scales of the plan that was replaced, so they compare).
// The steady-state step (DRIVING without replanning) does no heap allocation.
#include <array>
#include <functional>
#include <memory>
#include <polibot/drive_command_t.hpp>
#include <polibot/odometry_state_t.hpp>
#include <polibot/path_t.hpp>
#include <polibot/planner_status_t.hpp>
#include <polibot/pose_t.hpp>
#include <polibot/terrain_class_t.hpp>
#include <string>
#include <vector>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/core/node.hpp"
#include "polibot/core/params.hpp"
#include "polibot/core/world.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/msgs/terrain_patch.hpp"
#include "polibot/planner/hapf.hpp"
#include "polibot/planner/kinematics.hpp"
#include "polibot/planner/local_planner.hpp"
#include "polibot/planner/sinkage_model.hpp"

namespace polibot::planner {

struct PlannerNodeConfig {
  // map
  std::string dtm_path;        // empty: the embedded synthetic Mars terrain
  std::string materials_path;  // optional material GeoTIFF
  // "<file>: parameter 'map.dtm'" / "... 'map.materials'": the prefix of map load errors
  std::string dtm_source, materials_source;
  uint64_t synthetic_seed = 1;
  int downsample = 2;
  double alpha_rad = 20.0 * M_PI / 180.0;
  bool goal_from_map = true;  // synthetic map: use its goal when goal_m is not given
  double goal_m[2] = {0, 0};
  VehicleParams vehicle;      // from the world description (world.yaml)
  std::string geometry_file;  // the world's suspension geometry (sinkage service)
  HapfParams hapf;
  LocalPlannerParams local;
  // drive
  double max_speed_m_s = 0.4;
  double max_yaw_rate_rad_s = 0.6;
  double yaw_gain = 1.5;
  double turn_in_place_rad = 45.0 * M_PI / 180.0;
  double pursuit_lookahead_m = 1.0;
  double goal_tolerance_m = 1.0;
  double slow_down_m = 3.0;
  double max_sprocket_rad_s = 6.0;
  double track_slip = 0.0;
  double pose_timeout_s = 0.5;
  // replanning
  double replan_cost_threshold = 0.25;
  double terrain_ahead_m = 3.0;
  double terrain_radius_m = 1.5;
  double replan_min_interval_s = 5.0;
  bool terrain_feedback = true;     // false: terrain classes never change the map
  double terrain_spread_m = 80.0;   // region a disagreeing felt class applies to
  bool terrain_spread_unit = true;  // true: that region is the prior's material unit within it
  double terrain_spread_min_probability = 0.8;  // filtered-class posterior needed to spread
  double terrain_avoid_sinkage_mm = 5.0;  // > 0: spread cells sinking this much become obstacles
  int stuck_cycles_replan = 30;           // local planner without a path this many cycles -> replan
  // Immobilization hazard (POLIBOT_ODOMETRY immobilized, polibot-odometry): stop, back off
  // straight for backoff_s at backoff_speed, mark a disc of block_radius_m ahead of the rover as
  // obstacle in the global grid, replan (replan.hazard_* keys, optional).
  double hazard_backoff_s = 3.0;
  double hazard_backoff_speed_m_s = 0.1;
  double hazard_block_radius_m = 1.0;
  std::array<BekkerParams, 3> bekker;  // paved, gravel, sand: the world's soil table
  double gravity_m_s2 = 0;             // the world's g
};

// Reads onboard/planner/params/planner.yaml (every key validated; ParamError names the key).
// planner.yaml + the stack's world description (gravity, soils, vehicle, geometry).
PlannerNodeConfig read_planner_config(core::ParamReader& params, const core::World& world);

class PlannerNode final : public core::Node {
 public:
  using MonotonicUs = std::function<int64_t()>;
  // Loads the map and prepares all buffers. Throws std::runtime_error / ParamError on bad input
  // (missing DTM, goal off the map or in an obstacle). monotonic_us (optional) times the solves
  // for the status message; without it those fields are 0 (deterministic replay).
  explicit PlannerNode(const PlannerNodeConfig& config, MonotonicUs monotonic_us = nullptr);
  ~PlannerNode() override;
  const char* name() const override { return "planner"; }
  int64_t period_us() const override { return 100000; }
  std::vector<std::string> lcm_channels() const override;
  std::vector<std::string> published_channels() const override {
    return {msgs::kPlannerStatus, msgs::kPathGlobal, msgs::kPathLocal, msgs::kDriveCommand};
  }
  void on_lcm(const char* channel, const uint8_t* data, int size, int64_t utime) override;
  void step(int64_t now_us, core::NodeOutputs& out) override;
  int counters(core::Counter* out, int max) const override;
  // "NO_PATH: <detail>" while the planner cannot make progress (for the health message).
  const char* health_problem() const override;

  // For tests and tools.
  int8_t state() const { return status_.state; }
  const PlanningGrid& grid() const { return grid_; }
  const GlobalPlan& last_plan() const { return plan_; }
  const std::vector<std::array<double, 2>>& global_path() const { return gpath_; }
  const LocalPlanner& local() const { return *local_; }
  const planner_status_t& status() const { return status_; }
  const LocalCycleResult& last_local() const { return last_local_; }
  const std::vector<int8_t>& prior_material() const { return prior_material_; }

 private:
  // step() phases: read inputs -> compute -> publish -> record timing.
  struct StepInput {
    bool pose_fresh = false;
    double x = 0, y = 0, yaw = 0;  // last accepted pose (map frame)
  };
  struct StepMotion {
    bool drive = false;          // MODE_SPEED with v/omega, else MODE_STOP
    double v = 0, omega = 0;     // commanded body speeds
    bool publish_local = false;  // a local cycle ran: publish its path
  };
  StepInput read_inputs(int64_t now_us) const;
  void compute(int64_t now_us, const StepInput& in, StepMotion& m);
  void on_pose_missing();
  void on_pose_off_map();
  void drive_phase(int64_t now_us, const StepInput& in, StepMotion& m);
  void terrain_replan(int64_t now_us, double x, double y);
  void ingest_new_patch(double x, double y);
  void follow_local(int64_t now_us, const StepInput& in, double dgoal, StepMotion& m);
  void pursue(bool local_ok, const StepInput& in, double dgoal, StepMotion& m);
  double global_remaining_length(double x, double y) const;
  void publish_outputs(int64_t now_us, const StepMotion& m, core::NodeOutputs& out);
  void record_timing(int64_t t0);
  bool replan_interval_elapsed(int64_t now_us) const;
  void plan_global(double x, double y, int8_t state_while, int8_t reason);
  // The immobilization reaction; true while it drives the rover (back-off), v/omega set.
  bool hazard_reaction(int64_t now_us, double x, double y, double yaw, double& v, double& omega);
  // Writes the felt class into the grid (felt cells, and the spread region); false when the map
  // did not change. Sets felt_detail_ for the replan's status detail.
  bool apply_terrain_class();
  void paint_felt_corridor(int mat);
  int spread_felt_class(int mat);
  int spread_region(int r0, int c0, int k);  // fills unit_queue_ with the region's cells
  void avoid_spread_region(int mat, int r0, int c0, int k);
  bool undo_avoided_regions();  // false: none to give back
  // The avoid-or-cross decision over the pending candidate cells (header comment): leaves the
  // winning plan in plan_ (its field the planner's last solve) and the grid in its obstacle state.
  void plan_avoid_or_cross(const double start[2]);
  int mark_pending_obstacles();           // candidate cells -> tentative obstacles (value 2)
  void set_tentative_obstacles(bool on);  // tentative cells on/off as obstacles
  void settle_tentative(bool avoid);      // tentative cells -> avoided (1) or crossed (0)
  enum class Choice { kAvoid = 0, kCross = 1, kKeep = 2 };
  Choice choose_pooled(bool with_avoid);  // the pooled rule; appends to decision_detail_
  // Length the rover gives up turning on the spot onto a path from pts[i0] on (pursue's
  // turn-in-place primitive): an option's cost of changing path, added to its L in the pool.
  double realign_length_m(const std::array<double, 2>* pts, size_t n) const;
  void adopt_plan();                      // plan_'s best path becomes the path to follow
  PathMetrics remaining_metrics() const;  // of the followed path from the rover on
  double remaining_cost() const { return remaining_cost(cost_scale_); }
  double remaining_cost(const std::array<double, 4>& scale) const;
  void command(double v, double omega, bool enable, int8_t mode, int64_t now_us,
               core::NodeOutputs& out);
  void publish_path(const char* channel, const std::vector<std::array<double, 2>>& pts, int8_t kind,
                    double cost, int64_t now_us, core::NodeOutputs& out);
  size_t closest_global_index(double x, double y) const;
  bool retry_may_help() const;

  PlannerNodeConfig cfg_;
  MonotonicUs mono_;
  PlanningGrid grid_;
  std::vector<int8_t> prior_material_;  // the map's material layer at start (the prior)
  char felt_detail_[160] = {};          // what the last terrain class changed (status detail)
  std::vector<int8_t> spread_mark_;     // softest class spread to each cell so far (-1 none)
  std::vector<uint8_t> felt_mark_;      // 1 = a felt cell (the spread never overrides it)
  std::vector<int32_t> unit_queue_;     // flood fill of terrain_spread_unit (reserved: cells)
  std::vector<uint32_t> unit_visit_;    // cell visited by the fill whose stamp it holds
  uint32_t unit_stamp_ = 0;
  maps::ClearanceTransform clearance_ws_;  // clearance after obstacle changes, no allocation
  std::vector<uint8_t> soft_obstacle_;     // 1: an avoided sand region made the cell an obstacle
                                           // (2: tentatively, during the avoid-or-cross decision)
  std::vector<uint8_t> avoid_pending_;     // 1: a candidate for avoidance, not decided yet
  int64_t n_pending_cells_ = 0;            // cells with avoid_pending_ set
  GlobalPlan plan_alt_;                    // the avoiding plan of the decision (reserved)
  std::vector<PathMetrics> pooled_;        // the decision's candidate set (reserved)
  std::vector<double> pooled_totals_;
  char decision_detail_[128] = {};  // "avoid 0.412, cross 0.305, keep 0.300: kept the path"
  bool offer_keep_ = false;         // this plan may keep the followed path (terrain replans)
  bool kept_ = false;               // the last plan kept it (gpath_ unchanged)
  PathMetrics keep_metrics_;        // the followed path's remaining metrics (crossing map)
  double plan_start_[2] = {0, 0};   // start of the followed plan (a kept path keeps its field)
  int last_spread_ = 0;             // cells the last class softened by spreading
  double felt_sinkage_mm_ = 0;      // the last felt class's level-ground sinkage
  bool map_error_pending_ = false;  // softened cells on the remaining path, not replanned yet
  double cost_before_error_ = 0;    // remaining cost before that class (plan scales)
  std::unique_ptr<GlobalPlanner> gplanner_;
  std::unique_ptr<LocalPlanner> local_;
  std::unique_ptr<SinkageModel> sinkage_;
  TrackKinematics kin_;
  GlobalPlan plan_;
  std::vector<std::array<double, 2>> gpath_;
  std::array<double, 4> cost_scale_ = {1, 1, 1, 1};
  double cost_at_plan_ = 0;
  can::Encoder encoder_;
  // inputs
  pose_t pose_{};          // last accepted pose (finite, in range, yaw wrapped to [-pi, pi])
  pose_t pose_scratch_{};  // every pose is decoded and checked here first
  bool have_pose_ = false;
  int64_t pose_rx_us_ = 0;
  std::unique_ptr<msgs::TerrainPatchDecoder> patch_;
  bool patch_new_ = false;
  terrain_class_t terrain_{};
  terrain_class_t terrain_scratch_{};
  bool terrain_new_ = false;
  // outputs (preallocated)
  planner_status_t status_{};
  path_t path_msg_{};
  drive_command_t drive_{};
  bool global_dirty_ = false;
  bool planned_ = false;
  int64_t last_replan_us_ = 0;
  int stuck_ = 0;
  LocalCycleResult last_local_;
  // counters
  int64_t n_decode_errors_ = 0, n_steps_ = 0, n_can_fail_ = 0, n_stale_pose_ = 0, n_replans_ = 0;
  int64_t n_local_fail_ = 0;
  // immobilization hazard
  odometry_state_t odo_{};
  bool hazard_ = false, hazard_handled_ = false;
  int64_t backoff_until_us_ = -1;
  int64_t n_hazards_ = 0;
  int64_t n_pose_rejected_decode_ = 0, n_pose_rejected_nonfinite_ = 0, n_pose_rejected_range_ = 0;
  int64_t n_pose_off_map_ = 0, n_no_path_retries_ = 0, n_terrain_rejected_ = 0;
  int64_t n_cells_felt_ = 0, n_cells_spread_ = 0, n_terrain_replans_ = 0, n_cells_avoided_ = 0;
  int64_t n_regions_undone_ = 0;
  int64_t n_decisions_avoid_ = 0, n_decisions_cross_ = 0;
  mutable char problem_[300] = {};
};

}  // namespace polibot::planner
