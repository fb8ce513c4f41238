// Slope map (Eqs. 3.44-3.46), obstacle rule (Eq. 3.47), down-sampling, and the track kinematics
// (Eqs. 3.65-3.71) with the sprocket limit from thesis-reference.json.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "polibot/planner/kinematics.hpp"
#include "polibot/planner/sinkage_model.hpp"
#include "polibot/maps/terrain_analysis.hpp"

namespace pp = polibot::planner;
namespace maps = polibot::maps;

namespace {
maps::Dtm plane(int n, double res, double gx, double gy) {
  maps::Dtm d;
  d.resize(n, n, res);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      d.height_m[d.index(r, c)] = static_cast<float>(gx * d.x_of(c) + gy * d.y_of(r));
  return d;
}
}  // namespace

TEST(TerrainAnalysis, SlopeOfAPlaneIsItsGradient) {
  const auto d = plane(12, 0.5, 0.3, -0.4);
  const auto s = maps::compute_slope(d);
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 12; ++c) {
      EXPECT_NEAR(s.slx[d.index(r, c)], 0.3, 1e-5);
      EXPECT_NEAR(s.sly[d.index(r, c)], -0.4, 1e-5);
      EXPECT_NEAR(s.sl[d.index(r, c)], 0.5, 1e-5);
    }
}

TEST(TerrainAnalysis, ObstacleRuleUsesTanAlphaAndUnknownCells) {
  const double alpha = 20.0 * M_PI / 180.0;
  const auto below = plane(8, 1.0, std::tan(alpha) * 0.98, 0.0);
  const auto above = plane(8, 1.0, std::tan(alpha) * 1.02, 0.0);
  const auto ob = maps::obstacle_map(below, maps::compute_slope(below), alpha);
  const auto oa = maps::obstacle_map(above, maps::compute_slope(above), alpha);
  for (auto v : ob) EXPECT_EQ(v, 0);
  for (auto v : oa) EXPECT_EQ(v, 1);
  auto u = below;
  u.known[u.index(3, 3)] = 0;
  u.height_m[u.index(3, 3)] = std::nanf("");
  const auto ou = maps::obstacle_map(u, maps::compute_slope(u), alpha);
  EXPECT_EQ(ou[u.index(3, 3)], 1);
  EXPECT_EQ(ou[u.index(3, 4)], 0);  // one-sided difference next to the unknown cell
}

TEST(TerrainAnalysis, DownsampleAveragesAndKeepsWorstMaterial) {
  maps::Dtm d;
  d.resize(9, 9, 0.25);
  for (size_t i = 0; i < d.height_m.size(); ++i) {
    d.height_m[i] = static_cast<float>(i % 9);
    d.material[i] = maps::kMaterialPaved;
  }
  d.material[d.index(1, 1)] = maps::kMaterialSand;
  const auto s = maps::downsample(d, 3);
  EXPECT_EQ(s.rows, 3);
  EXPECT_DOUBLE_EQ(s.resolution_m, 0.75);
  EXPECT_FLOAT_EQ(s.height_m[s.index(0, 0)], 1.0f);  // mean of 0,1,2
  EXPECT_EQ(s.material[s.index(0, 0)], maps::kMaterialSand);
  EXPECT_EQ(s.material[s.index(1, 1)], maps::kMaterialPaved);
}

TEST(Kinematics, InverseAndForwardModelsAgree) {
  const auto v = pp::vehicle_params_from_world(
      polibot::core::load_world(polibot::core::default_world_path()));
  pp::TrackKinematics k;
  k.sprocket_radius_m = v.sprocket_radius_m;
  k.track_gauge_m = v.track_gauge_m;
  k.gearbox_ratio = v.gearbox_ratio;
  k.slip_left = 0.1;
  k.slip_right = 0.05;
  k.max_sprocket_rad_s = 100;
  const auto t = pp::track_speeds(k, 0.3, 0.2);
  EXPECT_FALSE(t.limited);
  EXPECT_NEAR(t.v_m_s, 0.3, 1e-12);
  EXPECT_NEAR(t.omega_rad_s, 0.2, 1e-12);
  EXPECT_NEAR(t.motor_rad_s[0], v.gearbox_ratio * t.sprocket_rad_s[0], 1e-12);
  EXPECT_GT(t.sprocket_rad_s[1], t.sprocket_rad_s[0]);  // turning left: right track faster
}

TEST(Kinematics, LimitScalesBothTracksAndKeepsCurvature) {
  pp::TrackKinematics k;
  k.max_sprocket_rad_s = 2.0;
  const auto t = pp::track_speeds(k, 1.0, 0.5);
  EXPECT_TRUE(t.limited);
  EXPECT_LE(std::fabs(t.sprocket_rad_s[0]), 2.0 + 1e-12);
  EXPECT_LE(std::fabs(t.sprocket_rad_s[1]), 2.0 + 1e-12);
  EXPECT_NEAR(t.v_m_s / t.omega_rad_s, 1.0 / 0.5, 1e-9);  // R_c = v / r (Eq. 3.64)
  const auto n = pp::track_speeds(k, std::nan(""), 0.1);
  EXPECT_EQ(n.sprocket_rad_s[0], 0.0);
  EXPECT_EQ(n.sprocket_rad_s[1], 0.0);
}

TEST(Kinematics, TurnOnTheSpotHasOppositeTracks) {
  pp::TrackKinematics k;
  const auto t = pp::track_speeds(k, 0.0, 0.4);
  EXPECT_NEAR(t.sprocket_rad_s[0], -t.sprocket_rad_s[1], 1e-12);
  double x = 0, y = 0, th = 0;
  pp::integrate_pose(t.v_m_s, t.omega_rad_s, 1.0, &x, &y, &th);
  EXPECT_NEAR(x, 0.0, 1e-12);
  EXPECT_NEAR(th, 0.4, 1e-12);
}

// The re-alignment length of the avoid-cross-or-keep decision: nothing for a path ahead or within
// turn_in_place, the turn on the spot beyond it as metres at max_speed.
TEST(Kinematics, RealignLengthIsTheTurnOnTheSpotBeyondTurnInPlace) {
  pp::PursuitTurn p;  // 1 m lookahead, 45 deg, 0.6 rad/s, 0.4 m/s (planner.yaml)
  p.turn_in_place_rad = M_PI / 4;
  auto line = [](double heading) {
    std::vector<std::array<double, 2>> v;
    for (int k = 0; k <= 10; ++k)
      v.push_back({10.0 + 0.5 * k * std::cos(heading), 20.0 + 0.5 * k * std::sin(heading)});
    return v;
  };
  const double yaw = 0.3;
  const auto ahead = line(yaw), side = line(yaw + M_PI / 6), behind = line(yaw + M_PI);
  EXPECT_EQ(pp::realign_length_m(ahead.data(), ahead.size(), 10.0, 20.0, yaw, p), 0.0);
  EXPECT_EQ(pp::realign_length_m(side.data(), side.size(), 10.0, 20.0, yaw, p), 0.0);
  // 180 deg: (pi - pi/4) / 0.6 rad/s = 3.93 s on the spot = 1.571 m at 0.4 m/s.
  EXPECT_NEAR(pp::realign_length_m(behind.data(), behind.size(), 10.0, 20.0, yaw, p),
              0.4 * (M_PI - M_PI / 4) / 0.6, 1e-9);
  // A 90 deg turn to the right counts like one to the left.
  const auto right = line(yaw - M_PI / 2), left = line(yaw + M_PI / 2);
  EXPECT_NEAR(pp::realign_length_m(right.data(), right.size(), 10.0, 20.0, yaw, p),
              pp::realign_length_m(left.data(), left.size(), 10.0, 20.0, yaw, p), 1e-12);
  EXPECT_EQ(pp::realign_length_m(behind.data(), 1, 10.0, 20.0, yaw, p), 0.0);
}
