// The planner Node driven directly (on_lcm / step with recording sinks): states, outputs, CAN
// frames, closed-loop driving to the goal on a small synthetic map, NO_PATH cases, terrain-aware
// replanning, zero allocations in the steady-state step, determinism, parameter validation.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <polibot/drive_command_t.hpp>
#include <polibot/path_t.hpp>
#include <polibot/planner_status_t.hpp>
#include <polibot/pose_t.hpp>
#include <polibot/terrain_class_t.hpp>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/core/alloc_counter.hpp"
#include "polibot/core/lcm_sinks.hpp"
#include "polibot/maps/mars_terrain.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/planner/kinematics.hpp"
#include "polibot/planner/planner_node.hpp"
#include "small_mars.hpp"

namespace pp = polibot::planner;
namespace maps = polibot::maps;
namespace msgs = polibot::msgs;
using polibot::core::NodeOutputs;
using polibot::core::RecordingSink;

namespace {
using pp::testing::mars_world;

class RecordingCan : public polibot::core::CanSink {
 public:
  explicit RecordingCan(size_t cap = 100000) { frames.reserve(cap); }
  bool send(const polibot::can::CanFrame& f) override {
    if (frames.size() < frames.capacity()) frames.push_back(f);
    return true;
  }
  std::vector<polibot::can::CanFrame> frames;
};

struct Scenario {
  std::string dir;
  maps::MarsTerrain terrain;
};

// A small synthetic map saved as GeoTIFF + materials (60 m at 0.25 m, start-goal 35-45 m).
const Scenario& small_scenario() {
  static Scenario s = [] {
    Scenario out;
    out.dir = (std::filesystem::temp_directory_path() / ("pb_node_" + std::to_string(::getpid())))
                  .string();
    std::filesystem::create_directories(out.dir);
    out.terrain = maps::generate_mars_scenario(pp::testing::small_mars_params());
    maps::save_dtm_geotiff(out.terrain.dtm, out.dir + "/dtm.tif");
    maps::save_material_map(out.terrain.dtm, out.dir + "/materials.tif");
    return out;
  }();
  return s;
}

pp::PlannerNodeConfig small_config() {
  const Scenario& s = small_scenario();
  std::string yaml = "map: {dtm: " + s.dir + "/dtm.tif, materials: " + s.dir +
                     "/materials.tif, downsample: 2}\n"
                     "goal_m: [" +
                     std::to_string(s.terrain.goal_m[0]) + ", " +
                     std::to_string(s.terrain.goal_m[1]) +
                     "]\n"
                     "hapf: {weights: [0.25, 0.25, 0.25, 0.25]}\n"
                     "local: {window_m: 20}\n"
                     "drive: {}\nreplan: {}\n";
  auto r = polibot::core::ParamReader::from_string(yaml, "test.yaml");
  return pp::read_planner_config(r, mars_world());
}

std::vector<uint8_t> encode_pose(double x, double y, double yaw, int64_t t) {
  polibot::pose_t p{};
  p.utime = t;
  p.position_m[0] = x;
  p.position_m[1] = y;
  p.rpy_rad[2] = yaw;
  p.orientation[0] = std::cos(yaw / 2);
  p.orientation[3] = std::sin(yaw / 2);
  std::vector<uint8_t> buf(p.getEncodedSize());
  p.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

template <class M>
M last_of(const RecordingSink& s, const std::string& ch) {
  auto all = s.decode_all<M>(ch);
  EXPECT_FALSE(all.empty()) << ch;
  return all.empty() ? M{} : all.back();
}

struct Sim {
  double x, y, yaw;
  int64_t t = 0;
};

// Drives the node in closed loop with the kinematic model (Eqs. 3.65-3.71) for up to n steps.
int drive(pp::PlannerNode& node, Sim& sim, RecordingSink& lcm, RecordingCan& can, int n) {
  NodeOutputs out{lcm, can};
  const pp::TrackKinematics k = [] {
    pp::TrackKinematics kk;
    const auto v = pp::vehicle_params_from_world(mars_world());
    kk.sprocket_radius_m = v.sprocket_radius_m;
    kk.track_gauge_m = v.track_gauge_m;
    return kk;
  }();
  for (int i = 0; i < n; ++i) {
    const auto pose = encode_pose(sim.x, sim.y, sim.yaw, sim.t);
    node.on_lcm(msgs::kPose, pose.data(), static_cast<int>(pose.size()), sim.t);
    lcm.clear();
    node.step(sim.t, out);
    if (node.state() == polibot::planner_status_t::STATE_GOAL_REACHED ||
        node.state() == polibot::planner_status_t::STATE_NO_PATH)
      return i;
    const auto cmd = last_of<polibot::drive_command_t>(lcm, msgs::kDriveCommand);
    double v, w;
    pp::body_speeds(k, cmd.sprocket_speed_rad_s[0], cmd.sprocket_speed_rad_s[1], &v, &w);
    for (int s = 0; s < 10; ++s) pp::integrate_pose(v, w, 0.01, &sim.x, &sim.y, &sim.yaw);
    sim.t += 100000;
  }
  return n;
}
// Counts published messages and keeps nothing (usable inside allocation scopes).
class NullSink : public polibot::core::MessageSink {
 public:
  void publish_raw(const char*, const uint8_t*, int, int64_t) override { ++n; }
  int n = 0;
};

}  // namespace

TEST(PlannerNode, IdleWithoutPoseSendsStopFrame) {
  pp::PlannerNode node(small_config());
  RecordingSink lcm;
  RecordingCan can;
  NodeOutputs out{lcm, can};
  node.step(1000, out);
  const auto st = last_of<polibot::planner_status_t>(lcm, msgs::kPlannerStatus);
  EXPECT_EQ(st.state, +polibot::planner_status_t::STATE_IDLE);
  EXPECT_EQ(st.reason, +polibot::planner_status_t::REASON_NO_POSE);
  ASSERT_EQ(can.frames.size(), 1u);
  polibot::can::Decoder dec;
  polibot::can::DecodedFrame f;
  ASSERT_EQ(dec.decode(can.frames[0], f), polibot::can::Reject::None);
  EXPECT_EQ(f.kind, polibot::can::FrameKind::MotorCommand);
  EXPECT_EQ(f.motor_command.mode, polibot::can::kModeStop);
  EXPECT_EQ(f.motor_command.speed_target_rad_s[0], 0.0);
}

TEST(PlannerNode, PlansDrivesAndReachesTheGoal) {
  const auto& sc = small_scenario();
  auto cfg = small_config();
  pp::PlannerNode node(cfg);
  RecordingSink lcm;
  RecordingCan can;
  Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
  // First step: global plan published, state DRIVING.
  {
    NodeOutputs out{lcm, can};
    const auto pose = encode_pose(sim.x, sim.y, sim.yaw, 0);
    node.on_lcm(msgs::kPose, pose.data(), static_cast<int>(pose.size()), 0);
    node.step(0, out);
    const auto g = last_of<polibot::path_t>(lcm, msgs::kPathGlobal);
    EXPECT_GT(g.n_points, 2);
    EXPECT_NEAR(g.x_m[g.n_points - 1], sc.terrain.goal_m[0], 1e-3);
    EXPECT_EQ(node.state(), +polibot::planner_status_t::STATE_DRIVING);
  }
  const double limit = cfg.max_sprocket_rad_s;
  const int steps = drive(node, sim, lcm, can, 3000);
  EXPECT_EQ(node.state(), +polibot::planner_status_t::STATE_GOAL_REACHED)
      << "after " << steps << " steps";
  EXPECT_LE(std::hypot(sim.x - sc.terrain.goal_m[0], sim.y - sc.terrain.goal_m[1]),
            cfg.goal_tolerance_m + 0.1);
  // Every MOTOR_CMD frame decodes and stays within the sprocket limit.
  polibot::can::Decoder dec;
  int n = 0;
  for (const auto& fr : can.frames) {
    polibot::can::DecodedFrame f;
    ASSERT_EQ(dec.decode(fr, f), polibot::can::Reject::None);
    ASSERT_LE(std::fabs(f.motor_command.speed_target_rad_s[0]), limit + 1e-3);
    ASSERT_LE(std::fabs(f.motor_command.speed_target_rad_s[1]), limit + 1e-3);
    ++n;
  }
  EXPECT_GT(n, 10);
}

// hapf.shorten.enabled (off by default, see onboard/planner/README.md): the node follows the
// shortened path, still reaches the goal, and the published global path is the shortened one.
// `on` (a shortening configuration) reaches the goal, and its first global path is shorter than
// the raw streamline's of the same map with shortening off.
void expect_shorter_path_to_goal(const pp::PlannerNodeConfig& on) {
  const auto& sc = small_scenario();
  auto off = small_config();
  off.hapf.shorten.enabled = false;
  float len[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    pp::PlannerNode node(k ? on : off);
    RecordingSink lcm;
    RecordingCan can;
    Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
    drive(node, sim, lcm, can, 1);
    len[k] = static_cast<float>(last_of<polibot::path_t>(lcm, msgs::kPathGlobal).length_m);
    if (!k) continue;
    const int steps = drive(node, sim, lcm, can, 3000);
    EXPECT_EQ(node.state(), +polibot::planner_status_t::STATE_GOAL_REACHED)
        << "after " << steps << " steps";
  }
  EXPECT_LT(len[1], len[0]);
}

TEST(PlannerNode, WithPathShorteningDrivesTheShorterPathToTheGoal) {
  auto on = small_config();
  on.hapf.shorten.enabled = true;
  expect_shorter_path_to_goal(on);
}

// hapf.shorten.all_candidates (every candidate shortened, each within its own streamline's
// clearance, chosen among the shortened paths): the node follows the winner to the goal.
TEST(PlannerNode, WithAllCandidatesShortenedDrivesAShorterPathToTheGoal) {
  auto on = small_config();
  on.hapf.shorten.enabled = true;
  on.hapf.shorten.keep_streamline_min_clearance = true;
  on.hapf.shorten.all_candidates = true;
  expect_shorter_path_to_goal(on);
}

TEST(PlannerNode, UnreachableGoalIsNoPathDetected) {
  const auto& sc = small_scenario();
  // Enclose the goal in a cliff ring (steep walls) and save the map.
  maps::Dtm d = sc.terrain.dtm;
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c) {
      const double dist =
          std::hypot(d.x_of(c) - sc.terrain.goal_m[0], d.y_of(r) - sc.terrain.goal_m[1]);
      if (dist > 3.0 && dist < 4.0) d.height_m[d.index(r, c)] += 5.0f;
    }
  const std::string path = sc.dir + "/ring.tif";
  maps::save_dtm_geotiff(d, path);
  auto cfg = small_config();
  cfg.dtm_path = path;
  pp::PlannerNode node(cfg);
  RecordingSink lcm;
  RecordingCan can;
  Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], 0};
  drive(node, sim, lcm, can, 3);
  EXPECT_EQ(node.state(), +polibot::planner_status_t::STATE_NO_PATH);
  EXPECT_EQ(node.status().reason, +polibot::planner_status_t::REASON_GOAL_UNREACHABLE);
  // Stop commands from then on.
  NodeOutputs out{lcm, can};
  lcm.clear();
  node.step(sim.t + 100000, out);
  const auto cmd = last_of<polibot::drive_command_t>(lcm, msgs::kDriveCommand);
  EXPECT_EQ(cmd.mode, +polibot::drive_command_t::MODE_STOP);
}

namespace {
// The first obstacle cell in row-major order (a cell next to free space on the small map).
int first_obstacle_cell(const pp::PlanningGrid& g) {
  for (size_t i = 0; i < g.obstacle.size(); ++i)
    if (g.obstacle[i]) return static_cast<int>(i);
  return -1;
}

// Puts the rover at the centre of the map's first obstacle cell and lets the node plan (2 steps);
// false when the map has no obstacle cell.
bool start_on_first_obstacle_cell(pp::PlannerNode& node) {
  const auto& g = node.grid();
  const int oi = first_obstacle_cell(g);
  if (oi < 0) return false;
  RecordingSink lcm;
  RecordingCan can;
  Sim sim{(oi % g.cols + 0.5) * g.resolution_m, (oi / g.cols + 0.5) * g.resolution_m, 0};
  drive(node, sim, lcm, can, 2);
  return true;
}
}  // namespace

TEST(PlannerNode, StartInObstacleAndGoalOffMapAreClearErrors) {
  const auto& sc = small_scenario();
  auto no_escape = small_config();
  no_escape.hapf.start_escape_m = 0;  // hapf.start_escape_m off: the start cell's error as is
  pp::PlannerNode node(no_escape);
  ASSERT_TRUE(start_on_first_obstacle_cell(node));
  EXPECT_EQ(node.state(), +polibot::planner_status_t::STATE_NO_PATH);
  EXPECT_EQ(node.status().reason, +polibot::planner_status_t::REASON_START_IN_OBSTACLE);
  auto cfg = small_config();
  cfg.goal_m[0] = -5.0;
  EXPECT_THROW(pp::PlannerNode bad(cfg), polibot::core::ParamError);
  (void)sc;
}

TEST(PlannerNode, StartInAnObstacleCellNextToFreeSpaceEscapesAndDrives) {
  pp::PlannerNode node(small_config());  // hapf.start_escape_m: 1.5 m by default
  ASSERT_TRUE(start_on_first_obstacle_cell(node));
  EXPECT_EQ(node.state(), +polibot::planner_status_t::STATE_DRIVING);
  EXPECT_NE(node.status().reason_detail.find("start escaped"), std::string::npos)
      << node.status().reason_detail;
}

TEST(PlannerNode, SteadyStateStepDoesNotAllocate) {
  const auto& sc = small_scenario();
  pp::PlannerNode node(small_config());
  RecordingSink lcm(16);
  RecordingCan can(4);
  Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
  drive(node, sim, lcm, can, 20);  // plan + warm-up
  ASSERT_EQ(node.state(), +polibot::planner_status_t::STATE_DRIVING);
  // Preencode inputs (encoding allocates), then count only on_lcm + step.
  std::vector<std::vector<uint8_t>> poses;
  for (int i = 0; i < 20; ++i)
    poses.push_back(encode_pose(sim.x + 0.01 * i, sim.y, sim.yaw, sim.t + i * 100000));
  polibot::terrain_class_t tc{};
  tc.class_id = 0;
  tc.class_name = "paved";
  tc.reason_detail = "";
  tc.difficulty = 0;
  std::vector<uint8_t> tbuf(tc.getEncodedSize());
  tc.encode(tbuf.data(), 0, static_cast<int>(tbuf.size()));
  NullSink null_lcm;
  NodeOutputs out{null_lcm, can};
  polibot::core::AllocationScope scope;
  for (int i = 0; i < 20; ++i) {
    const int64_t t = sim.t + i * 100000;
    node.on_lcm(msgs::kPose, poses[i].data(), static_cast<int>(poses[i].size()), t);
    if (i == 10) node.on_lcm(msgs::kTerrain, tbuf.data(), static_cast<int>(tbuf.size()), t);
    node.step(t, out);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(null_lcm.n, 20);
}

TEST(PlannerNode, SameInputsGiveIdenticalOutputs) {
  const auto& sc = small_scenario();
  std::vector<std::vector<uint8_t>> runs[2];
  for (int k = 0; k < 2; ++k) {
    pp::PlannerNode node(small_config());
    RecordingSink lcm;
    RecordingCan can;
    Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
    NodeOutputs out{lcm, can};
    for (int i = 0; i < 30; ++i) {
      const auto pose = encode_pose(sim.x + 0.05 * i, sim.y + 0.02 * i, sim.yaw, i * 100000);
      node.on_lcm(msgs::kPose, pose.data(), static_cast<int>(pose.size()), i * 100000);
      node.step(i * 100000, out);
    }
    for (const auto& m : lcm.messages()) runs[k].push_back(m.data);
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (size_t i = 0; i < runs[0].size(); ++i) EXPECT_EQ(runs[0][i], runs[1][i]) << "message " << i;
}

namespace {
// All-paved material map and eager replanning: sand felt under the rover is a surprise along the
// whole path ahead.
pp::PlannerNodeConfig paved_map_config(const std::string& file) {
  const auto& sc = small_scenario();
  maps::Dtm d = sc.terrain.dtm;
  std::fill(d.material.begin(), d.material.end(), maps::kMaterialPaved);
  maps::save_material_map(d, sc.dir + "/" + file);
  auto cfg = small_config();
  cfg.materials_path = sc.dir + "/" + file;
  cfg.replan_min_interval_s = 0;
  cfg.replan_cost_threshold = 0.05;
  cfg.terrain_ahead_m = 30.0;  // the felt class covers the path ahead
  cfg.terrain_radius_m = 3.0;
  return cfg;
}

std::vector<uint8_t> sand_class_bytes() {
  polibot::terrain_class_t tc{};
  tc.class_id = 2;
  tc.class_name = "sand";
  tc.difficulty = polibot::terrain_class_t::DIFFICULTY_HIGH;
  std::vector<uint8_t> buf(tc.getEncodedSize());
  tc.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}
}  // namespace

TEST(PlannerNode, SandFeltAheadRaisesTheCostAndReplans) {
  const auto& sc = small_scenario();
  pp::PlannerNode node(paved_map_config("paved.tif"));
  RecordingSink lcm;
  RecordingCan can;
  Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
  drive(node, sim, lcm, can, 2);
  ASSERT_EQ(node.status().n_replans, 0);
  const auto buf = sand_class_bytes();
  node.on_lcm(msgs::kTerrain, buf.data(), static_cast<int>(buf.size()), sim.t);
  drive(node, sim, lcm, can, 1);
  EXPECT_GE(node.status().n_replans, 1);
  EXPECT_EQ(node.status().reason, +polibot::planner_status_t::REASON_COST_INCREASE);
}

// A replan (felt sand raises the remaining cost) happens inside step(): fixed memory too.
TEST(PlannerNode, ReplanStepDoesNotAllocate) {
  const auto& sc = small_scenario();
  pp::PlannerNode node(paved_map_config("paved_alloc.tif"));
  RecordingSink lcm;
  RecordingCan can(4);
  Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
  drive(node, sim, lcm, can, 2);
  ASSERT_EQ(node.status().n_replans, 0);
  const auto tbuf = sand_class_bytes();
  const auto pose = encode_pose(sim.x, sim.y, sim.yaw, sim.t);
  NullSink null_lcm;
  NodeOutputs out{null_lcm, can};
  polibot::core::AllocationScope scope;
  node.on_lcm(msgs::kTerrain, tbuf.data(), static_cast<int>(tbuf.size()), sim.t);
  node.on_lcm(msgs::kPose, pose.data(), static_cast<int>(pose.size()), sim.t);
  node.step(sim.t, out);
  const size_t allocations = scope.allocations();
  ASSERT_EQ(node.status().n_replans, 1);
  EXPECT_EQ(allocations, 0u);
}

TEST(PlannerNode, ShippedParameterFileIsValidAndUnknownKeysFail) {
  auto r = polibot::core::ParamReader::from_file(POLIBOT_SOURCE_DIR
                                                 "/onboard/planner/params/planner.yaml");
  const auto cfg = pp::read_planner_config(r, mars_world());
  EXPECT_EQ(cfg.hapf.n_headings, 12);
  EXPECT_TRUE(cfg.dtm_path.empty());
  auto bad = polibot::core::ParamReader::from_string(
      "map: {}\nhapf: {weights: [0.25,0.25,0.25,0.25], bogus: 1}\n"
      "local: {}\ndrive: {}\nreplan: {}\n",
      "bad.yaml");
  try {
    pp::read_planner_config(bad, mars_world());
    FAIL();
  } catch (const polibot::core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("bogus"), std::string::npos);
  }
}

TEST(PlannerNode, IdleStepDoesNotAllocate) {
  pp::PlannerNode node(small_config());
  class NullSink : public polibot::core::MessageSink {
   public:
    void publish_raw(const char*, const uint8_t*, int, int64_t) override {}
  } null_lcm;
  RecordingCan can(4);
  NodeOutputs out{null_lcm, can};
  node.step(0, out);
  polibot::core::AllocationScope scope;
  for (int i = 1; i < 20; ++i) node.step(i * 100000, out);
  EXPECT_EQ(scope.allocations(), 0u);
}

namespace {
// An encoded POLIBOT_TERRAIN message whose filtered class is certain (posterior 1).
std::vector<uint8_t> confident_class_bytes(int8_t id, const char* name, int8_t difficulty) {
  polibot::terrain_class_t tc{};
  tc.class_id = tc.filtered_class_id = id;
  tc.class_name = tc.filtered_class_name = name;
  tc.difficulty = tc.filtered_difficulty = difficulty;
  tc.filtered_probability = 1.0;
  std::vector<uint8_t> buf(tc.getEncodedSize());
  tc.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}
std::vector<uint8_t> confident_sand_bytes() {
  return confident_class_bytes(2, "sand", polibot::terrain_class_t::DIFFICULTY_HIGH);
}
std::vector<uint8_t> confident_paved_bytes() {
  return confident_class_bytes(0, "paved", polibot::terrain_class_t::DIFFICULTY_LOW);
}
}  // namespace

namespace {
int64_t counter_of(const pp::PlannerNode& node, const char* name) {
  polibot::core::Counter c[64];
  const int n = node.counters(c, 64);
  for (int i = 0; i < n; ++i)
    if (std::string(c[i].name) == name) return c[i].value;
  return -1;
}
}  // namespace

// Sand felt right at the start on a map that says paved: the candidate region rings the rover
// (all but 2 m around it). The terrain replan waits for the replan interval (the next class, as
// polibot-proprio sends one per window); its avoiding plan cannot reach the goal, so the region is
// crossed: the rover drives on, never NO_PATH (seen in a live two-host run before the decision,
// when the region was an obstacle at once and the stuck local planner's replan found it).
TEST(PlannerNode, AvoidedRegionRingingTheRoverIsGivenBackWhicheverReplanFindsIt) {
  const auto& sc = small_scenario();
  auto cfg = paved_map_config("paved_ring.tif");
  cfg.terrain_ahead_m = 3.0;
  cfg.terrain_radius_m = 1.5;
  cfg.terrain_spread_m = 10.0;
  cfg.terrain_avoid_sinkage_mm = 1e-3;  // any sand sinkage: the region becomes an obstacle
  cfg.replan_min_interval_s = 2.0;
  cfg.stuck_cycles_replan = 3;
  pp::PlannerNode node(cfg);
  RecordingSink lcm;
  RecordingCan can;
  Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
  drive(node, sim, lcm, can, 2);
  const auto buf = confident_sand_bytes();
  node.on_lcm(msgs::kTerrain, buf.data(), static_cast<int>(buf.size()), sim.t);
  drive(node, sim, lcm, can, 25);
  node.on_lcm(msgs::kTerrain, buf.data(), static_cast<int>(buf.size()), sim.t);
  drive(node, sim, lcm, can, 35);
  EXPECT_NE(node.state(), +polibot::planner_status_t::STATE_NO_PATH) << node.status().reason_detail;
  EXPECT_GE(node.status().n_replans, 1);
  EXPECT_EQ(counter_of(node, "terrain_decisions_cross"), 1);
}

// Felt sand that becomes a candidate region (the avoid-or-cross decision toggles obstacles and
// their clearance, three plans) inside step():
// fixed memory too (the clearance layer is recomputed in place, maps::ClearanceTransform).
TEST(PlannerNode, AvoidedRegionStepDoesNotAllocate) {
  const auto& sc = small_scenario();
  auto cfg = paved_map_config("paved_avoid_alloc.tif");
  cfg.terrain_ahead_m = 3.0;
  cfg.terrain_radius_m = 1.5;
  cfg.terrain_avoid_sinkage_mm = 1e-3;
  pp::PlannerNode node(cfg);
  RecordingSink lcm;
  RecordingCan can(4);
  Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
  drive(node, sim, lcm, can, 2);
  const auto tbuf = confident_sand_bytes();
  const auto pose = encode_pose(sim.x, sim.y, sim.yaw, sim.t);
  NullSink null_lcm;
  NodeOutputs out{null_lcm, can};
  polibot::core::AllocationScope scope;
  node.on_lcm(msgs::kTerrain, tbuf.data(), static_cast<int>(tbuf.size()), sim.t);
  node.on_lcm(msgs::kPose, pose.data(), static_cast<int>(pose.size()), sim.t);
  node.step(sim.t, out);
  const size_t allocations = scope.allocations();
  // The region was a candidate for avoidance and decided in this step (avoided or crossed).
  ASSERT_GT(
      counter_of(node, "terrain_decisions_avoid") + counter_of(node, "terrain_decisions_cross"), 0);
  EXPECT_EQ(allocations, 0u);
}

namespace {
// The avoid-or-cross decision on the all-paved map: the rover drives 6 m feeling paved ground
// (its felt track, the way back out), then feels confident sand; the 5 m region around it is a
// candidate for avoidance (any sinkage) and the replan (no interval) decides at once.
// Returns the node's counters of decisions: {avoid, cross}.
// The decision tests' node: the all-paved map, a 5 m candidate region around felt sand (any
// sinkage), the given weights (Eq. 3.55).
pp::PlannerNodeConfig decision_config(const char* file, const std::array<double, 4>& w) {
  auto cfg = paved_map_config(file);
  cfg.terrain_ahead_m = 3.0;
  cfg.terrain_radius_m = 1.5;
  cfg.terrain_spread_m = 5.0;
  cfg.terrain_avoid_sinkage_mm = 1e-3;
  cfg.hapf.weights = w;
  return cfg;
}

// 15 s of driving that feels confident paved ground (the felt track, the way back out).
void drive_feeling_paved(pp::PlannerNode& node, Sim& sim, RecordingSink& lcm, RecordingCan& can) {
  const auto paved = confident_paved_bytes();
  for (int i = 0; i < 15; ++i) {
    node.on_lcm(msgs::kTerrain, paved.data(), static_cast<int>(paved.size()), sim.t);
    drive(node, sim, lcm, can, 10);
  }
}

std::array<int64_t, 2> decide_with_weights(const char* file, const std::array<double, 4>& w) {
  const auto& sc = small_scenario();
  pp::PlannerNode node(decision_config(file, w));
  RecordingSink lcm;
  RecordingCan can;
  Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
  drive_feeling_paved(node, sim, lcm, can);
  EXPECT_EQ(
      counter_of(node, "terrain_decisions_avoid") + counter_of(node, "terrain_decisions_cross"), 0);
  const auto sand = confident_sand_bytes();
  node.on_lcm(msgs::kTerrain, sand.data(), static_cast<int>(sand.size()), sim.t);
  drive(node, sim, lcm, can, 1);
  EXPECT_EQ(node.status().reason, +polibot::planner_status_t::REASON_COST_INCREASE)
      << node.status().reason_detail;
  return {counter_of(node, "terrain_decisions_avoid"), counter_of(node, "terrain_decisions_cross")};
}
}  // namespace

// Mostly length (Eq. 3.55 with w2 = 0.9, w4 = 0.1: sinkage must count, or felt sand changes no
// cost and nothing is replanned): crossing the region is the shorter way, so it is crossed (the
// region stays a cost, no obstacle).
TEST(PlannerNode, FeltSandIsCrossedWhenCrossingIsTheCheaperPath) {
  const auto d = decide_with_weights("paved_cross.tif", {0.0, 0.9, 0.0, 0.1});
  EXPECT_EQ(d[0], 0);
  EXPECT_EQ(d[1], 1);
}

// Sinkage alone (w4 = 1): the way around on paved ground sinks less, so the region is avoided.
TEST(PlannerNode, FeltSandIsAvoidedWhenAvoidingIsTheCheaperPath) {
  const auto d = decide_with_weights("paved_avoid.tif", {0.0, 0.0, 0.0, 1.0});
  EXPECT_EQ(d[0], 1);
  EXPECT_EQ(d[1], 0);
}

// A terrain replan whose new candidates are no cheaper than the path being followed keeps that
// path (the pooled rule's third option): the global path is unchanged and the detail says so.
// Length almost alone (w2 = 0.9, w4 = 0.1): the followed path, already aimed at the goal, is no
// longer than the new streamlines on the all-paved map.
TEST(PlannerNode, TerrainReplanKeepsTheFollowedPathWhenNoNewPathIsCheaper) {
  const auto& sc = small_scenario();
  pp::PlannerNode node(decision_config("paved_keep.tif", {0.0, 0.9, 0.0, 0.1}));
  RecordingSink lcm;
  RecordingCan can;
  Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
  drive_feeling_paved(node, sim, lcm, can);
  const auto before = node.global_path();
  const auto sand = confident_sand_bytes();
  node.on_lcm(msgs::kTerrain, sand.data(), static_cast<int>(sand.size()), sim.t);
  drive(node, sim, lcm, can, 1);
  const std::string detail = node.status().reason_detail;
  ASSERT_EQ(node.status().reason, +polibot::planner_status_t::REASON_COST_INCREASE) << detail;
  EXPECT_NE(detail.find("kept the path"), std::string::npos) << detail;
  EXPECT_EQ(node.global_path(), before);
}

namespace {
// A gravel map with a paved lane 6 m wide along the y axis through the start (the prior: a unit the
// imagery calls paved). Sand felt at the start spreads within `radius_m`; returns, over the cells
// the spread turned to sand (the felt corridor excepted: it is sand either way), how many lie in
// the lane and how many outside it.
std::array<int64_t, 2> spread_in_and_out_of_lane(bool unit, double radius_m, const char* file) {
  const auto& sc = small_scenario();
  maps::Dtm d = sc.terrain.dtm;
  const double x0 = sc.terrain.start_m[0];
  for (int r = 0; r < d.rows; ++r)
    for (int c = 0; c < d.cols; ++c)
      d.material[static_cast<size_t>(r) * d.cols + c] =
          std::abs((c + 0.5) * d.resolution_m - x0) <= 3.0 ? maps::kMaterialPaved
                                                           : maps::kMaterialGravel;
  maps::save_material_map(d, sc.dir + "/" + file);
  auto cfg = small_config();
  cfg.materials_path = sc.dir + "/" + file;
  cfg.terrain_ahead_m = 0.0;
  cfg.terrain_radius_m = 0.5;
  cfg.terrain_spread_m = radius_m;
  cfg.terrain_spread_unit = unit;
  pp::PlannerNode node(cfg);
  RecordingSink lcm;
  RecordingCan can;
  Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
  drive(node, sim, lcm, can, 1);
  const auto sand = confident_sand_bytes();
  node.on_lcm(msgs::kTerrain, sand.data(), static_cast<int>(sand.size()), sim.t);
  drive(node, sim, lcm, can, 1);
  const auto& g = node.grid();
  std::array<int64_t, 2> n{0, 0};
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const size_t i = g.index(r, c);
      if (g.material[i] != maps::kMaterialSand || node.prior_material()[i] == maps::kMaterialSand)
        continue;
      const double dx = (c + 0.5) * g.resolution_m - sim.x, dy = (r + 0.5) * g.resolution_m - sim.y;
      if (std::hypot(dx, dy) <= 1.5) continue;  // the felt corridor, under the rover
      ++n[node.prior_material()[i] == maps::kMaterialPaved ? 0 : 1];
    }
  return n;
}
}  // namespace

// terrain_spread_unit: sand felt in a lane the prior calls paved applies to the lane (the prior's
// material unit under the rover) as far as the radius, never to the gravel beside it, which the
// disk of the same radius softens too. The lane is longer than the radius: the unit reaches it.
TEST(PlannerNode, FeltSandSpreadsOverThePriorUnitUnderTheRoverNotTheGroundBesideIt) {
  const auto unit = spread_in_and_out_of_lane(true, 20.0, "lane_unit.tif");
  const auto disk = spread_in_and_out_of_lane(false, 20.0, "lane_disk.tif");
  EXPECT_GT(unit[0], 0);
  EXPECT_EQ(unit[1], 0) << "gravel cells beside the lane took the felt sand";
  EXPECT_GT(disk[1], 0) << "the disk did not reach the gravel beside the lane (no control)";
  // Along the lane the unit reaches as far as the radius: the lane part of the disk is the unit's.
  EXPECT_EQ(unit[0], disk[0]);
}

// A confident class that sinks less than terrain_avoid_sinkage_mm (as gravel's 1.7 mm against the
// shipped 5 mm in world.yaml) softens the map (felt and spread cells) but forces no map-error
// replan: by that parameter it is not worth a detour. Sand on the same node, same place, does (the
// control). Default felt corridor and spread; the all-paved map, so both classes are softer than
// the map and spread. The cost-rise trigger is out of the way (threshold 10): on a map that sank
// nowhere the plan's sinkage scale is a fallback and any felt sinkage is a large rise, which must
// replan.
TEST(PlannerNode, FeltGravelBelowTheAvoidSinkageForcesNoReplanSandDoes) {
  const auto& sc = small_scenario();
  for (const bool sand : {false, true}) {
    auto cfg = paved_map_config(sand ? "paved_gate_sand.tif" : "paved_gate_gravel.tif");
    cfg.replan_cost_threshold = 10.0;
    cfg.terrain_ahead_m = 3.0;
    cfg.terrain_radius_m = 1.5;
    cfg.terrain_avoid_sinkage_mm = 2.0;  // this world: gravel 0.6 mm, sand 3.7 mm (status detail)
    pp::PlannerNode node(cfg);
    RecordingSink lcm;
    RecordingCan can;
    Sim sim{sc.terrain.start_m[0], sc.terrain.start_m[1], sc.terrain.start_yaw_rad};
    drive_feeling_paved(node, sim, lcm, can);
    ASSERT_EQ(node.status().n_replans, 0);
    const auto felt =
        sand ? confident_sand_bytes()
             : confident_class_bytes(1, "gravel", polibot::terrain_class_t::DIFFICULTY_MEDIUM);
    node.on_lcm(msgs::kTerrain, felt.data(), static_cast<int>(felt.size()), sim.t);
    drive(node, sim, lcm, can, 1);
    EXPECT_GT(counter_of(node, "terrain_cells_spread"), 0) << node.status().reason_detail;
    EXPECT_EQ(node.status().n_replans, sand ? 1 : 0)
        << (sand ? "sand" : "gravel") << ": " << node.status().reason_detail;
  }
}
