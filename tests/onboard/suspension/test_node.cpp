#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "patch_encoder.hpp"
#include "polibot/core/alloc_counter.hpp"
#include "polibot/core/lcm_sinks.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/pose_t.hpp"
#include "polibot/suspension/suspension_node.hpp"

using namespace polibot::suspension;
namespace msgs = polibot::msgs;

namespace {
constexpr int kOk = polibot::suspension_state_t::STATUS_OK;
constexpr int kStale = polibot::suspension_state_t::STATUS_STALE;
constexpr int kNoInput = polibot::suspension_state_t::STATUS_NO_INPUT;

struct NullCan : polibot::core::CanSink {
  bool send(const polibot::can::CanFrame&) override { return true; }
};
// Keeps only the last message (preallocated: usable inside allocation scopes).
struct LastMessageSink : polibot::core::MessageSink {
  std::vector<uint8_t> last = std::vector<uint8_t>(512 * 1024);
  int size = 0;
  int count = 0;
  void publish_raw(const char*, const uint8_t* data, int n, int64_t) override {
    std::memcpy(last.data(), data, n);
    size = n;
    ++count;
  }
  polibot::suspension_state_t decode() const {
    polibot::suspension_state_t m;
    EXPECT_GT(m.decode(last.data(), 0, size), 0);
    return m;
  }
};

// The shipped params file with the shipped world description (source tree).
const polibot::core::World& world() {
  static const polibot::core::World w =
      polibot::core::load_world(polibot::core::default_world_path());
  return w;
}
SuspensionNodeConfig config() {
  polibot::core::ParamReader r = polibot::core::ParamReader::from_file(
      POLIBOT_SOURCE_DIR "/onboard/suspension/params/suspension.yaml");
  return read_suspension_params(r, world());
}

std::vector<uint8_t> pose_bytes(double x, double y, double yaw, double pitch = 0.0,
                                double roll = 0.0) {
  polibot::pose_t p{};
  p.utime = 1;
  p.position_m[0] = x;
  p.position_m[1] = y;
  p.rpy_rad[0] = roll;
  p.rpy_rad[1] = pitch;
  p.rpy_rad[2] = yaw;
  p.orientation[0] = 1.0;
  std::vector<uint8_t> b(p.getEncodedSize());
  p.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// The outputs of one node under test: the last published message and a CAN sink that drops.
struct Outputs {
  LastMessageSink sink;
  NullCan can;
  polibot::core::NodeOutputs out{sink, can};
};

void send_pose(SuspensionNode& node, double x, double y, double yaw, int64_t rx_us,
               double pitch = 0.0) {
  const auto pose = pose_bytes(x, y, yaw, pitch);
  node.on_lcm(msgs::kPose, pose.data(), static_cast<int>(pose.size()), rx_us);
}

void all_finite(const polibot::suspension_state_t& m) {
  for (int s = 0; s < 2; ++s) {
    const auto& d = m.side[s];
    const double v[] = {d.x_a_m,
                        d.z_a_m,
                        d.theta_rad,
                        d.joint_rad[0],
                        d.joint_rad[3],
                        d.normal_load_n[0],
                        d.normal_load_n[3],
                        d.tension_n[0],
                        d.tension_n[1],
                        d.spring_force_n[0],
                        d.spring_length_m[2],
                        d.sigma_n,
                        d.residual};
    for (double x : v) EXPECT_TRUE(std::isfinite(x));
  }
  EXPECT_TRUE(std::isfinite(m.pitch_predicted_rad));
  EXPECT_TRUE(std::isfinite(m.pitch_measured_rad));
  EXPECT_TRUE(std::isfinite(m.sinkage_m[0]) && std::isfinite(m.sinkage_m[1]));
}
}  // namespace

TEST(SuspensionNode, ParamsFileIsValid) {
  const SuspensionNodeConfig c = config();
  EXPECT_EQ(c.period_us, 50000);  // 20 Hz
}

TEST(SuspensionNode, BadParamIsNamed) {
  polibot::core::ParamReader r =
      polibot::core::ParamReader::from_string("period_us: 0\n", "bad.yaml");
  try {
    read_suspension_params(r, world());
    FAIL();
  } catch (const polibot::core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("period_us"), std::string::npos);
  }
}

TEST(SuspensionNode, ShippedSinkageSoilIsTheThesisRegolith) {
  const YAML::Node r =
      YAML::LoadFile(POLIBOT_DATA_DIR "/thesis-reference.json")["planning"]["regolith_bekker"];
  const SuspensionNodeConfig c = config();
  EXPECT_DOUBLE_EQ(c.sinkage_bekker.n, r["n"].as<double>());
  EXPECT_DOUBLE_EQ(c.sinkage_bekker.k_c, r["k_c"].as<double>());
  EXPECT_DOUBLE_EQ(c.sinkage_bekker.k_phi, r["k_phi"].as<double>());
}

TEST(SuspensionNode, GeometryGravityAndSoilComeFromTheWorld) {
  polibot::core::World w = world();
  w.gravity_m_s2 = 3.721;
  w.soils[polibot::core::kWorldSand].k_phi = 123.0;
  polibot::core::ParamReader r = polibot::core::ParamReader::from_file(
      POLIBOT_SOURCE_DIR "/onboard/suspension/params/suspension.yaml");
  const SuspensionNodeConfig c = read_suspension_params(r, w);
  EXPECT_EQ(c.geometry_file, w.geometry_file);
  EXPECT_DOUBLE_EQ(c.sinkage_gravity_m_s2, 3.721);
  EXPECT_DOUBLE_EQ(c.sinkage_bekker.k_phi, 123.0);
}

TEST(SuspensionNode, RigidSandInTheWorldIsRejected) {
  polibot::core::World w = world();
  w.soils[polibot::core::kWorldSand].rigid = true;
  polibot::core::ParamReader r = polibot::core::ParamReader::from_file(
      POLIBOT_SOURCE_DIR "/onboard/suspension/params/suspension.yaml");
  try {
    read_suspension_params(r, w);
    FAIL();
  } catch (const polibot::core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("soils.sand"), std::string::npos) << e.what();
  }
}

// The published sinkage uses the configured soil and gravity (n = 1: z is inversely
// proportional to k_c / b + k_phi and proportional to the load).
TEST(SuspensionNode, PublishedSinkageFollowsConfiguredSoilAndGravity) {
  auto sinkage_of = [](const SuspensionNodeConfig& c) {
    SuspensionNode node(c);
    Outputs o;
    send_pose(node, 0.0, 0.0, 0.0, 1000);
    node.step(2000, o.out);
    return static_cast<double>(o.sink.decode().sinkage_m[0]);
  };
  const SuspensionNodeConfig base = config();
  SuspensionNodeConfig stiff = base;
  stiff.sinkage_bekker.k_c = 0.0;
  const double b = load_geometry(base.geometry_file).track_width_m;
  stiff.sinkage_bekker.k_phi = 10.0 * (base.sinkage_bekker.k_c / b + base.sinkage_bekker.k_phi);
  SuspensionNodeConfig mars = base;
  mars.sinkage_gravity_m_s2 = 3.721;
  const double z = sinkage_of(base);
  ASSERT_GT(z, 0.0);
  EXPECT_NEAR(sinkage_of(stiff) / z, 0.1, 0.002);
  const double ratio = sinkage_of(mars) / z;
  EXPECT_LT(ratio, 0.6);  // lighter load; not exactly 3.721 / 9.81: wheel shares change too
  EXPECT_GT(ratio, 0.2);
}

TEST(SuspensionNode, NoPoseGivesNoInputStatus) {
  SuspensionNode node(config());
  Outputs o;
  node.step(1000, o.out);
  ASSERT_EQ(o.sink.count, 1);
  const auto m = o.sink.decode();
  EXPECT_EQ(m.status, kNoInput);
  all_finite(m);
}

TEST(SuspensionNode, FlatTerrainWithoutPatchPredictsBaselinePitch) {
  SuspensionNode node(config());
  Outputs o;
  send_pose(node, 10.0, 20.0, 0.3, 1000, 0.07);
  node.step(2000, o.out);
  const auto m = o.sink.decode();
  EXPECT_EQ(m.status, kOk);
  const PolibotGeometry g = load_geometry(config().geometry_file);
  EXPECT_NEAR(m.pitch_predicted_rad, g.calibration_config.theta_rad, 1e-6);
  EXPECT_DOUBLE_EQ(m.pitch_measured_rad, 0.07);
  EXPECT_EQ(m.side[0].n_contact, 4);
  EXPECT_FALSE(m.lost_contact_warning);
  EXPECT_GT(m.sinkage_m[0], 0.0);  // regolith in the shipped file
  all_finite(m);
}

TEST(SuspensionNode, BumpUnderTheLeftFrontWheelPitchesOnlyTheLeftSide) {
  SuspensionNode node(config());
  Outputs o;
  // Rover at (5, 5) heading +x; W3's contact 0.304 m ahead, left track at y = +0.3075.
  const auto patch = encode_patch(3.0, 3.0, 0.02, 160, 160, [](double x, double y) {
    return (std::fabs(x - 5.304) < 0.06 && y > 5.2 && y < 5.4) ? 0.03f : 0.0f;
  });
  const auto pose = pose_bytes(5.0, 5.0, 0.0);
  node.on_lcm(msgs::kTerrainPatch, patch.data(), static_cast<int>(patch.size()), 1000);
  node.on_lcm(msgs::kPose, pose.data(), static_cast<int>(pose.size()), 1000);
  node.step(2000, o.out);
  const auto m = o.sink.decode();
  EXPECT_EQ(m.status, kOk);
  EXPECT_LT(m.side[0].theta_rad, m.side[1].theta_rad - 0.01);  // the front rises on the left
  all_finite(m);
}

TEST(SuspensionNode, SolverFailureKeepsLastGoodStateAndCounts) {
  SuspensionNode node(config());
  Outputs o;
  send_pose(node, 5.0, 5.0, 0.0, 1000);
  node.step(2000, o.out);
  const auto good = o.sink.decode();
  // A 40 cm wall under W4 on both tracks: unsolvable.
  const auto patch = encode_patch(3.0, 3.0, 0.02, 160, 160, [](double x, double) {
    return (x < 5.304 - 0.15 && x > 5.304 - 0.3) ? 0.4f : 0.0f;
  });
  node.on_lcm(msgs::kTerrainPatch, patch.data(), static_cast<int>(patch.size()), 2500);
  node.step(3000, o.out);
  const auto m = o.sink.decode();
  EXPECT_EQ(m.status, kStale);
  EXPECT_GT(m.solves_failed, 0);
  EXPECT_DOUBLE_EQ(m.side[0].z_a_m, good.side[0].z_a_m);
  EXPECT_NE(m.side[0].solver_status, 0);
  all_finite(m);
}

TEST(SuspensionNode, GarbageAndNanMessagesAreCountedNotUsed) {
  SuspensionNode node(config());
  Outputs o;
  const uint8_t junk[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  node.on_lcm(msgs::kPose, junk, 8, 1000);
  node.on_lcm(msgs::kTerrainPatch, junk, 8, 1000);
  const auto nan_pose = pose_bytes(std::nan(""), 1.0, 0.0);
  node.on_lcm(msgs::kPose, nan_pose.data(), static_cast<int>(nan_pose.size()), 1000);
  node.step(2000, o.out);
  EXPECT_EQ(o.sink.decode().status, kNoInput);
  polibot::core::Counter c[8];
  const int n = node.counters(c, 8);
  int64_t bad = -1;
  for (int i = 0; i < n; ++i)
    if (std::string(c[i].name) == "bad_messages") bad = c[i].value;
  EXPECT_EQ(bad, 3);
}

TEST(SuspensionNode, SteadyStateStepDoesNotAllocate) {
  SuspensionNode node(config());
  Outputs o;
  const auto patch = encode_patch(3.0, 3.0, 0.02, 160, 160, [](double x, double) {
    return static_cast<float>(0.01 * std::sin(3.0 * x));
  });
  node.on_lcm(msgs::kTerrainPatch, patch.data(), static_cast<int>(patch.size()), 1000);
  std::vector<std::vector<uint8_t>> poses;
  for (int k = 0; k < 10; ++k) poses.push_back(pose_bytes(5.0 + 0.01 * k, 5.0, 0.01 * k));
  node.on_lcm(msgs::kPose, poses[0].data(), static_cast<int>(poses[0].size()), 1000);
  node.step(2000, o.out);  // warm-up
  polibot::core::AllocationScope scope;
  for (int k = 1; k < 10; ++k) {
    node.on_lcm(msgs::kPose, poses[k].data(), static_cast<int>(poses[k].size()), 2000 + k * 50000);
    node.on_lcm(msgs::kTerrainPatch, patch.data(), static_cast<int>(patch.size()),
                2000 + k * 50000);
    node.step(2000 + k * 50000 + 10, o.out);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(o.sink.count, 10);
}

// The failure path (unsolvable terrain: dogleg from the warm start, then from the initial guess,
// last good state kept) is real-time code too.
TEST(SuspensionNode, SolverFailureStepDoesNotAllocate) {
  SuspensionNode node(config());
  Outputs o;
  const auto wall = encode_patch(3.0, 3.0, 0.02, 160, 160, [](double x, double) {
    return (x < 5.304 - 0.15 && x > 5.304 - 0.3) ? 0.4f : 0.0f;  // 40 cm wall under W4
  });
  send_pose(node, 5.0, 5.0, 0.0, 1000);
  node.step(2000, o.out);  // good state first
  node.on_lcm(msgs::kTerrainPatch, wall.data(), static_cast<int>(wall.size()), 2500);
  node.step(3000, o.out);  // warm-up of the failure path
  ASSERT_EQ(o.sink.decode().status, kStale);
  const auto pose = pose_bytes(5.0, 5.0, 0.0);  // encoded before the scope (a vector)
  polibot::core::AllocationScope scope;
  for (int k = 1; k < 5; ++k) {
    node.on_lcm(msgs::kPose, pose.data(), static_cast<int>(pose.size()), 3000 + k * 50000);
    node.on_lcm(msgs::kTerrainPatch, wall.data(), static_cast<int>(wall.size()), 3000 + k * 50000);
    node.step(3000 + k * 50000 + 10, o.out);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(o.sink.decode().status, kStale);
}

TEST(SuspensionNode, NoInputStepDoesNotAllocate) {
  SuspensionNode node(config());
  Outputs o;
  node.step(1000, o.out);
  polibot::core::AllocationScope scope;
  for (int k = 1; k < 10; ++k) node.step(1000 + k * 50000, o.out);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(o.sink.count, 10);
}

TEST(SuspensionNode, SameInputsGiveIdenticalBytes) {
  std::vector<uint8_t> a, b;
  for (auto* dst : {&a, &b}) {
    SuspensionNode node(config());
    Outputs o;
    const auto patch = encode_patch(3.0, 3.0, 0.02, 160, 160, [](double x, double y) {
      return static_cast<float>(0.02 * std::sin(2.0 * x) * std::cos(y));
    });
    node.on_lcm(msgs::kTerrainPatch, patch.data(), static_cast<int>(patch.size()), 1000);
    for (int k = 0; k < 5; ++k) {
      const auto pose = pose_bytes(5.0 + 0.05 * k, 5.0, 0.1);
      node.on_lcm(msgs::kPose, pose.data(), static_cast<int>(pose.size()), 1000 + k * 50000);
      node.step(1000 + k * 50000 + 5, o.out);
    }
    dst->assign(o.sink.last.begin(), o.sink.last.begin() + o.sink.size);
  }
  EXPECT_EQ(a, b);
}
