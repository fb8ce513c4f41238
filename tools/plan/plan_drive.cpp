// polibot-plan drive: closed loop of the planner Node with the kinematic model (Eqs. 3.65-3.71)
// on a synthetic map whose true terrain has rocks the global map does not know; the perceived
// 40 m patches reveal them. Picture like Figs. 4.47-4.48: global path (red), driven trajectory
// (blue), local sources (red dots), sinks (blue dots), the unknown rocks (orange).
// --patch-keyframe-s S: the patches go to the node as the simulator sends them, a full patch
// (POLIBOT_TERRAIN_PATCH) every S s and deltas (POLIBOT_TERRAIN_PATCH_DELTA) in between; default 0:
// full patches only. Either way the node sees the same patches (drive.json is the same).
//   polibot-plan drive --seed N --out DIR [--rocks K] [--max-steps S] [--patch-keyframe-s S]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <polibot/drive_command_t.hpp>
#include <polibot/pose_t.hpp>
#include <set>
#include <stdexcept>
#include <utility>

#include "plan_commands.hpp"
#include "polibot/core/lcm_sinks.hpp"
#include "polibot/core/params.hpp"
#include "polibot/core/resources.hpp"
#include "polibot/maps/mars_terrain.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/msgs/terrain_patch.hpp"
#include "polibot/planner/kinematics.hpp"
#include "polibot/planner/planner_node.hpp"

namespace pp = polibot::planner;
namespace maps = polibot::maps;

namespace polibot::plan_tool {
namespace {
class CountingCan : public core::CanSink {
 public:
  bool send(const can::CanFrame&) override {
    ++n;
    return true;
  }
  int64_t n = 0;
};
}  // namespace

int cmd_drive(const Args& args) {
  args.only({"out", "seed", "params", "world", "rocks", "max-steps", "patch-keyframe-s"});
  const std::string out = args.str("out");
  std::filesystem::create_directories(out);
  maps::MarsTerrainParams mp;
  mp.seed = static_cast<uint64_t>(args.num("seed", 1));
  const maps::MarsTerrain terr = maps::generate_mars_scenario(mp);
  maps::save_dtm_geotiff(terr.dtm, out + "/dtm.tif");
  maps::save_material_map(terr.dtm, out + "/materials.tif");
  auto r = core::ParamReader::from_file(args.str("params", core::find_config("planner.yaml")));
  pp::PlannerNodeConfig cfg =
      pp::read_planner_config(r, core::load_world(args.str("world", core::default_world_path())));
  cfg.dtm_path = out + "/dtm.tif";
  cfg.materials_path = out + "/materials.tif";
  cfg.goal_m[0] = terr.goal_m[0];
  cfg.goal_m[1] = terr.goal_m[1];
  cfg.goal_from_map = false;
  pp::PlannerNode node(cfg);
  core::RecordingSink lcm(64);
  CountingCan can;
  core::NodeOutputs outs{lcm, can};
  // First step: the global plan (the rocks go on it afterwards, unknown to the global map).
  double x = terr.start_m[0], y = terr.start_m[1], yaw = terr.start_yaw_rad;
  auto send_pose = [&](int64_t t) {
    pose_t p{};
    p.utime = t;
    p.position_m[0] = x;
    p.position_m[1] = y;
    p.rpy_rad[2] = yaw;
    std::vector<uint8_t> b(p.getEncodedSize());
    p.encode(b.data(), 0, static_cast<int>(b.size()));
    node.on_lcm(msgs::kPose, b.data(), static_cast<int>(b.size()), t);
  };
  send_pose(0);
  node.step(0, outs);
  if (node.state() != planner_status_t::STATE_DRIVING)
    throw std::runtime_error("planner did not start driving: " + node.status().reason_detail);
  const std::vector<std::array<double, 2>> global0 = node.global_path();
  maps::Dtm truth = terr.dtm;
  const int n_rocks = static_cast<int>(args.num("rocks", 6));
  std::vector<std::array<double, 3>> rocks;
  for (int k = 0; k < n_rocks; ++k) {
    const auto& q = global0[global0.size() * (k + 1) / (n_rocks + 1)];
    rocks.push_back({q[0], q[1], 0.6});
    for (int rr = 0; rr < truth.rows; ++rr)
      for (int cc = 0; cc < truth.cols; ++cc) {
        const double d = std::hypot(truth.x_of(cc) - q[0], truth.y_of(rr) - q[1]);
        if (d < 0.6)
          truth.height_m[truth.index(rr, cc)] +=
              static_cast<float>(0.5 * std::sqrt(1 - d * d / 0.36));
      }
  }
  pp::TrackKinematics k;
  const pp::VehicleParams& veh = cfg.vehicle;
  k.sprocket_radius_m = veh.sprocket_radius_m;
  k.track_gauge_m = veh.track_gauge_m;
  std::vector<std::array<double, 2>> driven{{x, y}}, sources, sinks;
  std::set<std::pair<long, long>> seen_src, seen_sink;
  const int max_steps = static_cast<int>(args.num("max-steps", 6000));
  const double keyframe_s = args.num("patch-keyframe-s", 0);
  if (!(keyframe_s >= 0 && keyframe_s <= 3600))
    throw std::runtime_error("--patch-keyframe-s: 0..3600 s");
  int step = 1;
  constexpr int kCells = msgs::kPatchMaxCells;  // 40 m of 0.25 m cells
  msgs::TerrainPatchWriter patch;
  patch.reset(kCells, kCells, truth.resolution_m);
  msgs::TerrainPatchDeltaEncoder stream(std::llround(keyframe_s * 1e6));
  std::vector<uint8_t> b;
  for (; step < max_steps; ++step) {
    const int64_t t = step * 100000LL;
    const auto cmd = lcm.decode_all<drive_command_t>(msgs::kDriveCommand);
    double v = 0, w = 0;
    if (!cmd.empty())
      pp::body_speeds(k, cmd.back().sprocket_speed_rad_s[0], cmd.back().sprocket_speed_rad_s[1], &v,
                      &w);
    for (int s = 0; s < 10; ++s) pp::integrate_pose(v, w, 0.01, &x, &y, &yaw);
    driven.push_back({x, y});
    lcm.clear();
    send_pose(t);
    if (step % 5 == 0) {  // 2 Hz perception: 40 m of true heights around the rover
      const int r0 = truth.row_of(y) - kCells / 2, c0 = truth.col_of(x) - kCells / 2;
      for (int rr = 0; rr < kCells; ++rr) {
        float* row = patch.row(rr);
        for (int cc = 0; cc < kCells; ++cc)
          row[cc] = truth.in_bounds(r0 + rr, c0 + cc)
                        ? truth.height_m[truth.index(r0 + rr, c0 + cc)]
                        : msgs::kUnknownHeight;
      }
      const terrain_patch_t& full = patch.stamp(t, truth.x_of(c0), truth.y_of(r0));
      const bool delta = stream.encode(full);
      if (delta) {
        b.resize(stream.delta().getEncodedSize());
        stream.delta().encode(b.data(), 0, static_cast<int>(b.size()));
      } else {
        b.resize(full.getEncodedSize());
        full.encode(b.data(), 0, static_cast<int>(b.size()));
      }
      node.on_lcm(delta ? msgs::kTerrainPatchDelta : msgs::kTerrainPatch, b.data(),
                  static_cast<int>(b.size()), t);
    }
    node.step(t, outs);
    // Marks deduplicated on a 0.5 m lattice (sources are re-derived every cycle).
    auto mark = [](std::set<std::pair<long, long>>& seen, std::vector<std::array<double, 2>>& v,
                   double mx, double my) {
      if (seen.insert({std::lround(mx * 2), std::lround(my * 2)}).second) v.push_back({mx, my});
    };
    for (const auto& s : node.local().sources()) mark(seen_src, sources, s[0], s[1]);
    if (node.last_local().sink_active)
      mark(seen_sink, sinks, node.last_local().sink_m[0], node.last_local().sink_m[1]);
    if (node.state() == planner_status_t::STATE_GOAL_REACHED ||
        node.state() == planner_status_t::STATE_NO_PATH)
      break;
  }
  double len = 0;
  for (size_t i = 0; i + 1 < driven.size(); ++i)
    len += std::hypot(driven[i + 1][0] - driven[i][0], driven[i + 1][1] - driven[i][1]);
  double min_rock = 1e9;  // closest approach of the rover centre to an unknown rock's centre
  for (const auto& d : driven)
    for (const auto& rk : rocks)
      min_rock = std::min(min_rock, std::hypot(d[0] - rk[0], d[1] - rk[1]));
  // Picture.
  const pp::PlanningGrid& g = node.grid();
  const int scale = std::max(1, 800 / std::max(g.rows, g.cols));
  cv::Mat img(g.rows, g.cols, CV_8UC3);
  for (int rr = 0; rr < g.rows; ++rr)
    for (int cc = 0; cc < g.cols; ++cc) {
      const size_t i = g.index(rr, cc);
      cv::Vec3b col(235, 235, 235);
      if (g.material[i] == maps::kMaterialSand) col = cv::Vec3b(140, 230, 250);
      if (g.obstacle[i]) col = cv::Vec3b(30, 30, 30);
      img.at<cv::Vec3b>(g.rows - 1 - rr, cc) = col;
    }
  cv::resize(img, img, cv::Size(), scale, scale, cv::INTER_NEAREST);
  auto px = [&](double px_x, double px_y) {
    return cv::Point(static_cast<int>(px_x / g.resolution_m * scale),
                     static_cast<int>((g.rows - px_y / g.resolution_m) * scale));
  };
  for (size_t i = 0; i + 1 < global0.size(); ++i)
    cv::line(img, px(global0[i][0], global0[i][1]), px(global0[i + 1][0], global0[i + 1][1]),
             cv::Scalar(0, 0, 220), 1, cv::LINE_AA);
  for (size_t i = 0; i + 1 < driven.size(); i += 1)
    cv::line(img, px(driven[i][0], driven[i][1]), px(driven[i + 1][0], driven[i + 1][1]),
             cv::Scalar(220, 60, 0), 2, cv::LINE_AA);
  for (const auto& s : sources) cv::circle(img, px(s[0], s[1]), 2, cv::Scalar(0, 0, 255), -1);
  for (const auto& s : sinks) cv::circle(img, px(s[0], s[1]), 2, cv::Scalar(255, 0, 0), -1);
  for (const auto& rk : rocks)
    cv::circle(img, px(rk[0], rk[1]), std::max(3, static_cast<int>(rk[2] / g.resolution_m * scale)),
               cv::Scalar(0, 140, 255), 1, cv::LINE_AA);
  cv::imwrite(out + "/drive.png", img);
  const bool reached = node.state() == planner_status_t::STATE_GOAL_REACHED;
  std::ofstream js(out + "/drive.json");
  js << "{\"reached_goal\": " << (reached ? "true" : "false")
     << ", \"state\": " << static_cast<int>(node.state()) << ", \"steps\": " << step
     << ", \"sim_time_s\": " << step * 0.1 << ", \"driven_length_m\": " << len
     << ", \"final_distance_to_goal_m\": " << std::hypot(x - terr.goal_m[0], y - terr.goal_m[1])
     << ", \"n_replans\": " << node.status().n_replans << ", \"source_marks\": " << sources.size()
     << ", \"sink_marks\": " << sinks.size()
     << ", \"rock_radius_m\": 0.6, \"min_distance_to_rock_centre_m\": " << min_rock
     << ", \"can_frames\": " << can.n << ", \"patch_keyframes\": " << stream.keyframes()
     << ", \"patch_deltas\": " << stream.deltas() << "}\n";
  std::printf(
      "drive: %s after %d steps (%.1f s), driven %.1f m, %d replans, %zu source and %zu sink marks "
      "-> %s/drive.png\n",
      reached ? "goal reached" : "goal NOT reached", step, step * 0.1, len, node.status().n_replans,
      sources.size(), sinks.size(), out.c_str());
  return reached ? 0 : 3;
}

}  // namespace polibot::plan_tool
