// The planner Node's behaviour does not depend on how the terrain patches travel: the same closed
// loop (kinematic model, rocks the global map does not know, revealed by the 2 Hz perceived
// patches) driven with full patches on POLIBOT_TERRAIN_PATCH and with keyframes + deltas
// (POLIBOT_TERRAIN_PATCH_DELTA, msgs::TerrainPatchDeltaEncoder as the simulator sends them) gives
// byte-identical outputs: every LCM message (status, paths, drive commands) and every CAN frame.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <polibot/drive_command_t.hpp>
#include <polibot/pose_t.hpp>
#include <string>
#include <vector>

#include "polibot/core/lcm_sinks.hpp"
#include "polibot/maps/mars_terrain.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/msgs/terrain_patch.hpp"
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

struct Scenario {
  std::string dir;
  maps::MarsTerrain terrain;
  maps::Dtm truth;  // the terrain with rocks on the straight line to the goal, unknown to the map
};

const Scenario& scenario() {
  static Scenario s = [] {
    Scenario out;
    out.dir =
        (std::filesystem::temp_directory_path() / ("pb_patch_delta_" + std::to_string(::getpid())))
            .string();
    std::filesystem::create_directories(out.dir);
    out.terrain = maps::generate_mars_scenario(pp::testing::small_mars_params());
    maps::save_dtm_geotiff(out.terrain.dtm, out.dir + "/dtm.tif");
    maps::save_material_map(out.terrain.dtm, out.dir + "/materials.tif");
    out.truth = out.terrain.dtm;
    const double* a = out.terrain.start_m;
    const double* b = out.terrain.goal_m;
    for (double f : {0.3, 0.55, 0.8}) {
      const double qx = a[0] + f * (b[0] - a[0]), qy = a[1] + f * (b[1] - a[1]);
      maps::Dtm& t = out.truth;
      for (int r = 0; r < t.rows; ++r)
        for (int c = 0; c < t.cols; ++c) {
          const double d = std::hypot(t.x_of(c) - qx, t.y_of(r) - qy);
          if (d < 0.8) t.height_m[t.index(r, c)] += static_cast<float>(0.6 * (1 - d / 0.8));
        }
    }
    return out;
  }();
  return s;
}

pp::PlannerNodeConfig config() {
  const Scenario& s = scenario();
  const std::string yaml = "map: {dtm: " + s.dir + "/dtm.tif, materials: " + s.dir +
                           "/materials.tif, downsample: 2}\ngoal_m: [" +
                           std::to_string(s.terrain.goal_m[0]) + ", " +
                           std::to_string(s.terrain.goal_m[1]) +
                           "]\nhapf: {weights: [0.25, 0.25, 0.25, 0.25]}\n"
                           "local: {window_m: 20}\ndrive: {}\nreplan: {}\n";
  auto r = polibot::core::ParamReader::from_string(yaml, "test.yaml");
  return pp::read_planner_config(r, mars_world());
}

enum class Patches { kNone, kFull, kDeltas };
constexpr double kRangeM = 8.0;  // perception range

struct LoopRun {
  std::vector<std::string> channels;
  std::vector<std::vector<uint8_t>> messages;
  std::vector<polibot::can::CanFrame> frames;
  int steps = 0;
  int state = -1;
  int64_t keyframes = 0, deltas = 0;
  int64_t deltas_applied = -1, deltas_rejected = -1;
};

int64_t counter(const pp::PlannerNode& node, const char* name) {
  polibot::core::Counter c[64];
  const int n = node.counters(c, 64);
  for (int i = 0; i < n; ++i)
    if (std::strcmp(c[i].name, name) == 0) return c[i].value;
  return -1;
}

// Closed loop for up to 300 s: pose every 100 ms, a 40 m patch of the true terrain around the
// rover every 500 ms (the window snapped to the map's cells, as the simulator does) in which only
// the cells within kRangeM of the rover are seen. The range is inside the local window (20 m), so
// the cells a delta carries (those coming into view, those going out of it) reach the local
// planner before the next keyframe: a delta rebuilt wrong changes the outputs.
LoopRun drive(Patches mode) {
  const Scenario& sc = scenario();
  const maps::Dtm& truth = sc.truth;
  pp::PlannerNode node(config());
  RecordingSink lcm;
  polibot::core::RecordingCanSink can(1000000);
  NodeOutputs out{lcm, can};
  pp::TrackKinematics k;
  const auto v = pp::vehicle_params_from_world(mars_world());
  k.sprocket_radius_m = v.sprocket_radius_m;
  k.track_gauge_m = v.track_gauge_m;
  constexpr int kCells = msgs::kPatchMaxCells;
  msgs::TerrainPatchWriter patch;
  patch.reset(kCells, kCells, truth.resolution_m);
  msgs::TerrainPatchDeltaEncoder stream(mode == Patches::kDeltas ? 5000000 : 0);
  double x = sc.terrain.start_m[0], y = sc.terrain.start_m[1], yaw = sc.terrain.start_yaw_rad;
  LoopRun run;
  for (int i = 0; i < 3000; ++i, ++run.steps) {
    const int64_t t = i * 100000LL;
    polibot::pose_t p{};
    p.utime = t;
    p.position_m[0] = x;
    p.position_m[1] = y;
    p.rpy_rad[2] = yaw;
    p.orientation[0] = std::cos(yaw / 2);
    p.orientation[3] = std::sin(yaw / 2);
    std::vector<uint8_t> pb(p.getEncodedSize());
    p.encode(pb.data(), 0, static_cast<int>(pb.size()));
    node.on_lcm(msgs::kPose, pb.data(), static_cast<int>(pb.size()), t);
    if (mode != Patches::kNone && i % 5 == 0) {
      const int r0 = truth.row_of(y) - kCells / 2, c0 = truth.col_of(x) - kCells / 2;
      for (int r = 0; r < kCells; ++r)
        for (int c = 0; c < kCells; ++c) {
          const bool seen = truth.in_bounds(r0 + r, c0 + c) &&
                            std::hypot(truth.x_of(c0 + c) - x, truth.y_of(r0 + r) - y) <= kRangeM;
          patch.row(r)[c] =
              seen ? truth.height_m[truth.index(r0 + r, c0 + c)] : msgs::kUnknownHeight;
        }
      const polibot::terrain_patch_t& full = patch.stamp(t, truth.x_of(c0), truth.y_of(r0));
      const bool delta = stream.encode(full);
      std::vector<uint8_t> b(delta ? stream.delta().getEncodedSize() : full.getEncodedSize());
      if (delta)
        stream.delta().encode(b.data(), 0, static_cast<int>(b.size()));
      else
        full.encode(b.data(), 0, static_cast<int>(b.size()));
      node.on_lcm(delta ? msgs::kTerrainPatchDelta : msgs::kTerrainPatch, b.data(),
                  static_cast<int>(b.size()), t);
    }
    lcm.clear();
    node.step(t, out);
    for (const auto& m : lcm.messages()) {
      run.channels.push_back(m.channel);
      run.messages.push_back(m.data);
    }
    run.state = node.state();
    if (run.state == polibot::planner_status_t::STATE_GOAL_REACHED ||
        run.state == polibot::planner_status_t::STATE_NO_PATH)
      break;
    const auto cmds = lcm.decode_all<polibot::drive_command_t>(msgs::kDriveCommand);
    double vv = 0, w = 0;
    if (!cmds.empty())
      pp::body_speeds(k, cmds.back().sprocket_speed_rad_s[0], cmds.back().sprocket_speed_rad_s[1],
                      &vv, &w);
    for (int s = 0; s < 10; ++s) pp::integrate_pose(vv, w, 0.01, &x, &y, &yaw);
  }
  run.frames = can.frames_;
  run.keyframes = stream.keyframes();
  run.deltas = stream.deltas();
  run.deltas_applied = counter(node, "patch_deltas_applied");
  int64_t rejected = 0;
  for (int i = 1; i < msgs::TerrainPatchDecoder::kNumDeltaCounters; ++i)
    rejected += counter(node, msgs::TerrainPatchDecoder::delta_counter_name(i));
  run.deltas_rejected = rejected;
  return run;
}

const LoopRun& full_run() {
  static const LoopRun r = drive(Patches::kFull);
  return r;
}
}  // namespace

TEST(PlannerNodePatchDelta, FullPatchRunReachesTheGoal) {
  EXPECT_EQ(full_run().state, +polibot::planner_status_t::STATE_GOAL_REACHED)
      << "after " << full_run().steps << " steps";
  EXPECT_GT(full_run().keyframes, 20);
  EXPECT_EQ(full_run().deltas, 0);
}

// Without the check that the patches matter, equal outputs would prove nothing.
TEST(PlannerNodePatchDelta, PatchesChangeTheBehaviour) {
  const LoopRun none = drive(Patches::kNone);
  EXPECT_NE(none.messages, full_run().messages);
}

TEST(PlannerNodePatchDelta, DeltasGiveByteIdenticalOutputs) {
  const LoopRun& full = full_run();
  const LoopRun delta = drive(Patches::kDeltas);
  EXPECT_GT(delta.deltas, 4 * delta.keyframes);  // mostly deltas: the test is about them
  EXPECT_EQ(delta.deltas_applied, delta.deltas);
  EXPECT_EQ(delta.deltas_rejected, 0);
  EXPECT_EQ(delta.steps, full.steps);
  EXPECT_EQ(delta.state, full.state);
  ASSERT_EQ(delta.messages.size(), full.messages.size());
  for (size_t i = 0; i < full.messages.size(); ++i) {
    ASSERT_EQ(delta.channels[i], full.channels[i]) << "message " << i;
    ASSERT_EQ(delta.messages[i], full.messages[i]) << "message " << i << " on " << full.channels[i];
  }
  ASSERT_EQ(delta.frames.size(), full.frames.size());
  for (size_t i = 0; i < full.frames.size(); ++i) {
    const auto &a = delta.frames[i], &b = full.frames[i];
    ASSERT_EQ(a.id, b.id) << "frame " << i;
    ASSERT_EQ(a.dlc, b.dlc) << "frame " << i;
    ASSERT_EQ(std::memcmp(a.data, b.data, sizeof a.data), 0) << "frame " << i;
  }
}
