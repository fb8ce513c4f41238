// The planner Node fed hostile poses (issue 16): a finite but absurd yaw must not hang it, a
// rejected (truncated) pose must not touch the live state, NaN / off-map poses are rejected or
// reported and the planner recovers when good poses arrive, NaN never reaches the status.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <polibot/odometry_state_t.hpp>
#include <polibot/planner_status_t.hpp>
#include <polibot/pose_t.hpp>
#include <polibot/terrain_class_t.hpp>

#include "polibot/core/lcm_decode.hpp"
#include "polibot/core/lcm_sinks.hpp"
#include "polibot/core/world.hpp"
#include "polibot/maps/mars_terrain.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/planner/planner_node.hpp"
#include "small_mars.hpp"

namespace pp = polibot::planner;
namespace maps = polibot::maps;
namespace msgs = polibot::msgs;
using polibot::planner_status_t;
using polibot::core::NodeOutputs;
using polibot::core::RecordingSink;

namespace {

class NullCan : public polibot::core::CanSink {
 public:
  bool send(const polibot::can::CanFrame&) override { return true; }
};

struct Scenario {
  std::string dir;
  maps::MarsTerrain terrain;
};

const Scenario& scenario() {
  static Scenario s = [] {
    Scenario out;
    out.dir =
        (std::filesystem::temp_directory_path() / ("pb_hostile_" + std::to_string(::getpid())))
            .string();
    std::filesystem::create_directories(out.dir);
    out.terrain = maps::generate_mars_scenario(pp::testing::small_mars_params());
    maps::save_dtm_geotiff(out.terrain.dtm, out.dir + "/dtm.tif");
    return out;
  }();
  return s;
}

pp::PlannerNodeConfig config() {
  const Scenario& s = scenario();
  const std::string yaml = "map: {dtm: " + s.dir + "/dtm.tif, downsample: 2}\n" + "goal_m: [" +
                           std::to_string(s.terrain.goal_m[0]) + ", " +
                           std::to_string(s.terrain.goal_m[1]) +
                           "]\nhapf: {weights: [0.25, 0.25, 0.25, 0.25]}\nlocal: {window_m: 20}\n"
                           "drive: {}\nreplan: {min_interval_s: 1.0}\n";
  auto r = polibot::core::ParamReader::from_string(yaml, "test.yaml");
  return pp::read_planner_config(r, polibot::core::load_world(polibot::core::default_world_path()));
}

std::vector<uint8_t> encode_pose(double x, double y, double yaw, int64_t t) {
  polibot::pose_t p{};
  p.utime = t;
  p.position_m[0] = x;
  p.position_m[1] = y;
  p.rpy_rad[2] = yaw;
  p.orientation[0] = 1;
  std::vector<uint8_t> buf(p.getEncodedSize());
  p.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

int64_t counter(const pp::PlannerNode& n, const char* name) {
  polibot::core::Counter c[64];
  const int k = n.counters(c, 64);
  for (int i = 0; i < k; ++i)
    if (std::strcmp(c[i].name, name) == 0) return c[i].value;
  ADD_FAILURE() << "no counter " << name;
  return -1;
}

struct Rig {
  pp::PlannerNode node{config()};
  RecordingSink lcm;
  NullCan can;
  NodeOutputs out{lcm, can};
  int64_t t = 0;
  void pose(double x, double y, double yaw) {
    const auto b = encode_pose(x, y, yaw, t);
    node.on_lcm(msgs::kPose, b.data(), static_cast<int>(b.size()), t);
  }
  void step() {
    node.step(t, out);
    t += 100000;
  }
};
}  // namespace

// Old code: wrap() subtracted 2*pi until in range: 1e20 never gets there (spins for ever).
TEST(PlannerNodeHostile, HugeFiniteYawDoesNotHang) {
  Rig r;
  const auto& sc = scenario();
  r.pose(sc.terrain.start_m[0], sc.terrain.start_m[1], 1e20);
  r.step();
  r.pose(sc.terrain.start_m[0], sc.terrain.start_m[1], 1e3);  // large but a real angle: wrapped
  r.step();
  r.step();
  EXPECT_EQ(counter(r.node, "pose_rejected_range"), 1);
  EXPECT_EQ(r.node.state(), +planner_status_t::STATE_DRIVING);
  const auto st = r.lcm.decode_all<planner_status_t>(msgs::kPlannerStatus).back();
  EXPECT_TRUE(std::isfinite(st.commanded_omega_rad_s));
}

// Old code: decode() wrote the truncated pose's first fields into the live pose before failing.
TEST(PlannerNodeHostile, TruncatedPoseLeavesTheLivePoseAlone) {
  Rig r;
  const auto& sc = scenario();
  r.pose(sc.terrain.start_m[0], sc.terrain.start_m[1], 0.0);
  r.step();
  const double d0 = r.node.status().distance_to_goal_m;
  auto bad = encode_pose(sc.terrain.goal_m[0], sc.terrain.goal_m[1], 0.0, r.t);
  bad.resize(40);  // hash + utime + x + part of y: decode fails after writing utime and x
  r.node.on_lcm(msgs::kPose, bad.data(), static_cast<int>(bad.size()), r.t);
  r.step();
  EXPECT_EQ(counter(r.node, "pose_rejected_decode"), 1);
  EXPECT_NEAR(r.node.status().distance_to_goal_m, d0, 1e-9);
}

// Old code: a NaN first pose was planned from -> NO_PATH for good, even after good poses.
TEST(PlannerNodeHostile, NanFirstPoseIsRejectedAndGoodPosesPlan) {
  Rig r;
  const auto& sc = scenario();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.pose(nan, sc.terrain.start_m[1], 0.0);
  r.step();
  EXPECT_EQ(r.node.state(), +planner_status_t::STATE_IDLE);
  EXPECT_EQ(counter(r.node, "pose_rejected_nonfinite"), 1);
  r.pose(sc.terrain.start_m[0], sc.terrain.start_m[1], 0.0);
  r.step();
  EXPECT_EQ(r.node.state(), +planner_status_t::STATE_DRIVING);
}

// Old code: an off-map first pose gave NO_PATH (off map) for good, with no health problem.
TEST(PlannerNodeHostile, OffMapPoseIsReportedAndThePlannerRecovers) {
  Rig r;
  const auto& sc = scenario();
  r.pose(-50.0, -50.0, 0.0);
  r.step();
  EXPECT_EQ(r.node.state(), +planner_status_t::STATE_NO_PATH);
  EXPECT_EQ(r.node.status().reason, +planner_status_t::REASON_OFF_MAP);
  ASSERT_NE(r.node.health_problem(), nullptr);
  EXPECT_NE(std::string(r.node.health_problem()).find("off the map"), std::string::npos);
  r.pose(sc.terrain.start_m[0], sc.terrain.start_m[1], 0.0);
  r.step();
  EXPECT_EQ(r.node.state(), +planner_status_t::STATE_DRIVING);
  EXPECT_EQ(r.node.health_problem(), nullptr);
}

// Old code: NaN poses while driving were accepted and the status carried NaN.
TEST(PlannerNodeHostile, NanPoseWhileDrivingNeverReachesTheStatus) {
  Rig r;
  const auto& sc = scenario();
  r.pose(sc.terrain.start_m[0], sc.terrain.start_m[1], 0.0);
  r.step();
  const double inf = std::numeric_limits<double>::infinity();
  r.pose(sc.terrain.start_m[0], std::nan(""), 0.0);
  r.step();
  r.pose(sc.terrain.start_m[0], sc.terrain.start_m[1], inf);
  r.step();
  EXPECT_EQ(counter(r.node, "pose_rejected_nonfinite"), 2);
  for (const auto& st : r.lcm.decode_all<planner_status_t>(msgs::kPlannerStatus)) {
    EXPECT_TRUE(std::isfinite(st.distance_to_goal_m));
    EXPECT_TRUE(std::isfinite(st.commanded_v_m_s));
    EXPECT_TRUE(std::isfinite(st.commanded_omega_rad_s));
  }
}

// Found by fuzz_lcm_messages: lcm-gen's string decode throws std::length_error on a string length
// of 0; from on_lcm that ended the process. Now it is a counted decode error.
TEST(PlannerNodeHostile, TerrainClassWithZeroStringLengthIsADecodeError) {
  Rig r;
  polibot::terrain_class_t c{};
  c.class_name = "sand";
  c.reason_detail = "ok";
  std::vector<uint8_t> b(c.getEncodedSize());
  c.encode(b.data(), 0, static_cast<int>(b.size()));
  // hash 8 + utime 8 + window_start 8 + class_id 1, then the class_name length (big-endian)
  b[25] = b[26] = b[27] = b[28] = 0;
  const int64_t before = counter(r.node, "lcm_decode_errors");
  EXPECT_NO_THROW(r.node.on_lcm(msgs::kTerrain, b.data(), static_cast<int>(b.size()), 0));
  EXPECT_EQ(counter(r.node, "lcm_decode_errors"), before + 1);
}

// Found by fuzz_lcm_messages: lcm-gen computes `len - 1` on the string length: INT32_MIN overflows
// (undefined behaviour, in practice a 2 GB read beyond the message). The planner pre-checks the
// string lengths of POLIBOT_TERRAIN before decoding.
TEST(PlannerNodeHostile, TerrainClassWithMinimumStringLengthIsADecodeError) {
  Rig r;
  polibot::terrain_class_t c{};
  c.class_name = "sand";
  c.reason_detail = "ok";
  std::vector<uint8_t> b(c.getEncodedSize());
  c.encode(b.data(), 0, static_cast<int>(b.size()));
  b[25] = 0x80;
  b[26] = b[27] = b[28] = 0;
  EXPECT_FALSE(polibot::core::terrain_class_strings_ok(b.data(), static_cast<int>(b.size())));
  const int64_t before = counter(r.node, "lcm_decode_errors");
  r.node.on_lcm(msgs::kTerrain, b.data(), static_cast<int>(b.size()), 0);
  EXPECT_EQ(counter(r.node, "lcm_decode_errors"), before + 1);
  c.encode(b.data(), 0, static_cast<int>(b.size()));
  EXPECT_TRUE(polibot::core::terrain_class_strings_ok(b.data(), static_cast<int>(b.size())));
}

// The third string of terrain_class_t (filtered_class_name) is checked too: a length of
// INT32_MIN there used to pass terrain_class_strings_ok and reach decode().
TEST(PlannerNodeHostile, TerrainClassFilteredNameLengthIsChecked) {
  polibot::terrain_class_t c{};
  c.class_name = "sand";
  c.reason_detail = "ok";
  c.filtered_class_name = "sand";
  std::vector<uint8_t> b(c.getEncodedSize());
  c.encode(b.data(), 0, static_cast<int>(b.size()));
  ASSERT_TRUE(polibot::core::terrain_class_strings_ok(b.data(), static_cast<int>(b.size())));
  // hash 8, utime 8, window 8, class_id 1, "sand" 4+5, difficulty 1, reason 1, "ok" 4+3, 897 fixed
  const size_t at = 8 + 8 + 8 + 1 + 9 + 2 + 7 + 897;
  ASSERT_EQ(b[at + 3], 5);  // the length of "sand\0"
  b[at] = 0x80;
  b[at + 3] = 0;
  EXPECT_FALSE(polibot::core::terrain_class_strings_ok(b.data(), static_cast<int>(b.size())));
}

// POLIBOT_ODOMETRY with a detail length of 0 (std::length_error out of on_lcm: the planner died)
// or INT32_MIN is a counted decode error.
TEST(PlannerNodeHostile, OdometryDetailLengthOutOfTheMessageIsADecodeError) {
  Rig r;
  polibot::odometry_state_t o{};
  o.detail = "tracking";
  std::vector<uint8_t> b(o.getEncodedSize());
  o.encode(b.data(), 0, static_cast<int>(b.size()));
  const int64_t before = counter(r.node, "lcm_decode_errors");
  for (uint8_t first : {uint8_t{0}, uint8_t{0x80}}) {
    b[17] = first;  // detail length: after hash 8, utime 8, status 1
    b[18] = b[19] = b[20] = 0;
    EXPECT_NO_THROW(r.node.on_lcm(msgs::kOdometry, b.data(), static_cast<int>(b.size()), 0));
  }
  EXPECT_EQ(counter(r.node, "lcm_decode_errors"), before + 2);
}

// Issue 16: map.dtm naming a missing file, or a file that is no raster, is reported by file and
// key (it was "DTM '<path>': GDAL cannot open it", which names neither).
TEST(PlannerNodeHostile, MapPathKeyErrorsNameTheFileAndTheKey) {
  const std::string dir = scenario().dir;
  const std::string tail =
      "hapf: {weights: [0.25, 0.25, 0.25, 0.25]}\nlocal: {}\ndrive: {}\n"
      "replan: {}\ngoal_m: [1, 1]\n";
  const auto world = polibot::core::load_world(polibot::core::default_world_path());
  auto missing = polibot::core::ParamReader::from_string(
      "map: {dtm: " + dir + "/absent.tif}\n" + tail, "planner.yaml");
  try {
    pp::read_planner_config(missing, world);
    FAIL() << "a missing DTM file was accepted";
  } catch (const polibot::core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("planner.yaml: parameter 'map.dtm'"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("absent.tif"), std::string::npos) << e.what();
  }
  std::ofstream(dir + "/text.tif") << "this is not a raster\n";
  auto text = polibot::core::ParamReader::from_string("map: {dtm: " + dir + "/text.tif}\n" + tail,
                                                      "planner.yaml");
  const pp::PlannerNodeConfig cfg = pp::read_planner_config(text, world);
  try {
    pp::PlannerNode node(cfg);
    FAIL() << "a text file was loaded as a DTM";
  } catch (const polibot::core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("planner.yaml: parameter 'map.dtm': DTM"),
              std::string::npos)
        << e.what();
  }
}
