#include <gtest/gtest.h>

#include <cmath>

#include "polibot/odometry/kinematics.hpp"
#include "polibot/odometry/monitors.hpp"

using namespace polibot::odometry;

TEST(Kinematics, OneSprocketRevolutionIsOneCircumference) {
  TrackGeometry g;
  const int32_t counts = static_cast<int32_t>(g.encoder_counts_per_rev * g.gear_ratio);
  EXPECT_NEAR(track_displacement_m(g, counts, 0), 2 * M_PI * g.sprocket_radius_m, 1e-12);
  EXPECT_NEAR(track_displacement_m(g, 0, counts), -2 * M_PI * g.sprocket_radius_m, 1e-12);
}

TEST(Kinematics, EncoderWrapIsNotAJump) {
  TrackGeometry g;
  const double step = track_displacement_m(g, 100, 0);
  EXPECT_NEAR(track_displacement_m(g, INT32_MIN + 99, INT32_MAX), step, 1e-12);
}

TEST(Kinematics, BodyRatesFollowEquations368To371) {
  TrackGeometry g;
  // Equal tracks, no slip: straight at u.
  BodyRates b = body_rates(g, 0.3, 0.3, 0, 0);
  EXPECT_NEAR(b.v_x_m_s, 0.3, 1e-12);
  EXPECT_NEAR(b.r_rad_s, 0.0, 1e-12);
  // Counter-rotating tracks: turn on the spot, r = 2u / B.
  b = body_rates(g, -0.1, 0.1, 0, 0);
  EXPECT_NEAR(b.v_x_m_s, 0.0, 1e-12);
  EXPECT_NEAR(b.r_rad_s, 0.2 / g.track_gauge_m, 1e-12);
  // Slip reduces each track's ground speed by (1 - S).
  b = body_rates(g, 0.4, 0.4, 0.5, 0.25);
  EXPECT_NEAR(b.v_x_m_s, 0.5 * (0.2 + 0.3), 1e-12);
  EXPECT_NEAR(b.r_rad_s, (0.3 - 0.2) / g.track_gauge_m, 1e-12);
}

TEST(Kinematics, IntegratePlanarClosesASquare) {
  PlanarPose p{1.0, 2.0, 0.0};
  for (int side = 0; side < 4; ++side) {
    integrate_planar(p, 5.0, 0.0);
    integrate_planar(p, 0.0, M_PI / 2);
  }
  EXPECT_NEAR(p.x_m, 1.0, 1e-9);
  EXPECT_NEAR(p.y_m, 2.0, 1e-9);
  EXPECT_NEAR(std::abs(wrap_angle(p.yaw_rad)), 0.0, 1e-9);
}

TEST(Kinematics, WrapAngleRangeAndNonFinite) {
  EXPECT_NEAR(wrap_angle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * M_PI + 0.1), -M_PI + 0.1, 1e-12);
  EXPECT_EQ(wrap_angle(NAN), 0.0);
}

TEST(Monitors, AlignerAveragesAndRestartsOnMotion) {
  StaticAligner a(1.0);
  const double g[3] = {0.001, -0.002, 0.003};
  const double pitch = 0.05, roll = -0.02;
  const double f[3] = {-9.81 * std::sin(pitch), 9.81 * std::sin(roll) * std::cos(pitch),
                       9.81 * std::cos(roll) * std::cos(pitch)};
  for (int k = 0; k < 50; ++k) a.add(k * 10000, true, g, f);
  EXPECT_FALSE(a.aligned());
  a.add(500000, false, g, f);  // moved: start again
  EXPECT_EQ(a.restarts(), 1);
  EXPECT_EQ(a.progress(), 0.0);
  bool done = false;
  for (int k = 0; k <= 101 && !done; ++k) done = a.add(600000 + k * 10000, true, g, f);
  ASSERT_TRUE(done);
  double b[3], r, p;
  a.result(b, r, p);
  EXPECT_NEAR(b[0], g[0], 1e-12);
  EXPECT_NEAR(b[2], g[2], 1e-12);
  EXPECT_NEAR(r, roll, 1e-9);
  EXPECT_NEAR(p, pitch, 1e-9);
}

TEST(Monitors, HazardNeedsHoldTimeAndADrivenTrack) {
  HazardConfig c;
  c.slip_level = 0.8;
  c.hold_s = 2.0;
  c.clear_level = 0.5;
  c.min_track_speed_m_s = 0.03;
  ImmobilizationMonitor m(c);
  const double high[2] = {0.9, 0.2}, low[2] = {0.3, 0.2}, driven[2] = {0.3, 0.3},
               stopped[2] = {0.0, 0.0};
  for (int k = 0; k < 190; ++k) EXPECT_FALSE(m.update(k * 10000, high, driven));  // 1.9 s
  EXPECT_EQ(m.tracks(), 1);
  EXPECT_NEAR(m.above_s(1890000), 1.89, 1e-9);
  bool raised = false;
  for (int k = 190; k < 220; ++k) raised = m.update(k * 10000, high, driven);
  EXPECT_TRUE(raised);
  EXPECT_EQ(m.raised(), 1);
  EXPECT_FALSE(m.update(2300000, low, driven));  // below the clear level: cleared
  // Slip of a stopped track is no evidence.
  ImmobilizationMonitor s(c);
  for (int k = 0; k < 500; ++k) EXPECT_FALSE(s.update(k * 10000, high, stopped));
}
