#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "polibot/proprio/signals.hpp"

using namespace polibot::proprio;

namespace {
SignalInputs full_inputs() {
  SignalInputs in;
  in.fx_n = 30;
  in.fz_n = 240;
  in.td_nm = 9;
  in.current_a = 6;
  in.pwm = 0.4;
  in.bus_v = 24.5;
  in.speed_rad_s[0] = 1.2;
  in.speed_rad_s[1] = 0.8;
  in.accel_m_s2[0] = 0.1;
  in.accel_m_s2[1] = -0.2;
  in.accel_m_s2[2] = 9.7;
  in.gyro_rad_s[0] = 0.01;
  in.gyro_rad_s[1] = -0.02;
  in.gyro_rad_s[2] = 0.03;
  in.inputs = kAllInputs;
  return in;
}
VehicleConstants constants() {
  VehicleConstants k;
  k.sprocket_radius_m = 0.1;
  k.track_vertical_stiffness_n_m = 2e5;
  k.motor_efficiency = 0.85;
  k.torque_per_amp_nm_a = 1.7;
  return k;
}
}  // namespace

TEST(Signals, DirectSignalsCopyTheirInputs) {
  const SignalInputs in = full_inputs();
  double s[kNumSignals];
  EXPECT_EQ(compute_signals(in, constants(), s), 0u);
  EXPECT_EQ(s[kFx], in.fx_n);
  EXPECT_EQ(s[kFz], in.fz_n);
  EXPECT_EQ(s[kTd], in.td_nm);
  EXPECT_EQ(s[kCurrent], in.current_a);
  EXPECT_EQ(s[kPwm], in.pwm);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(s[kAx + a], in.accel_m_s2[a]);
    EXPECT_EQ(s[kGyroX + a], in.gyro_rad_s[a]);
  }
}

TEST(Signals, IndirectSignalsFollowEquations3_9To3_18) {
  const SignalInputs in = full_inputs();
  const VehicleConstants k = constants();
  double s[kNumSignals];
  compute_signals(in, k, s);
  const double r = k.sprocket_radius_m - in.fz_n / k.track_vertical_stiffness_n_m;  // 3.12
  const double dx = (in.td_nm - in.fx_n * r) / in.fz_n;                             // 3.11
  const double wm = 0.5 * (in.speed_rad_s[0] + in.speed_rad_s[1]);
  EXPECT_DOUBLE_EQ(s[kMechPower], in.td_nm * in.speed_rad_s[0]);
  EXPECT_DOUBLE_EQ(s[kElecPower], k.motor_efficiency * in.bus_v * in.pwm * in.current_a);
  EXPECT_DOUBLE_EQ(s[kForceOffset], dx);
  EXPECT_DOUBLE_EQ(s[kMu1], in.fx_n / in.fz_n);
  EXPECT_DOUBLE_EQ(s[kMu2], in.td_nm / (in.fz_n * r));
  EXPECT_DOUBLE_EQ(s[kMu3], in.current_a * k.torque_per_amp_nm_a / (in.fz_n * r));
  EXPECT_DOUBLE_EQ(s[kSpeedDev], std::fabs(in.speed_rad_s[0] - wm));
  EXPECT_DOUBLE_EQ(s[kSpeedDevNorm], (in.speed_rad_s[0] - wm) / wm);
  EXPECT_DOUBLE_EQ(s[kSinkage], r * (1 - std::cos(2 * dx / r)));
}

TEST(Signals, UnloadedWheelIsFlaggedAndStaysFinite) {
  SignalInputs in = full_inputs();
  in.fz_n = 0;
  double s[kNumSignals];
  EXPECT_TRUE(compute_signals(in, constants(), s) & kFlagOutOfRange);
  for (double v : s) EXPECT_TRUE(std::isfinite(v));
}

TEST(Signals, NonFiniteInputIsFlaggedNeverPropagated) {
  SignalInputs in = full_inputs();
  in.gyro_rad_s[1] = std::numeric_limits<double>::quiet_NaN();
  in.td_nm = std::numeric_limits<double>::infinity();
  double s[kNumSignals];
  EXPECT_TRUE(compute_signals(in, constants(), s) & kFlagOutOfRange);
  for (double v : s) EXPECT_TRUE(std::isfinite(v));
}

TEST(Signals, StandingStillIsFlaggedAndNormalisedSpeedDeviationIsZero) {
  SignalInputs in = full_inputs();
  in.speed_rad_s[0] = 0.001;
  in.speed_rad_s[1] = -0.001;
  double s[kNumSignals];
  EXPECT_TRUE(compute_signals(in, constants(), s) & kFlagNotMoving);
  EXPECT_EQ(s[kSpeedDevNorm], 0.0);
}

TEST(Signals, AbsentInputsGiveZeroAndTheirSignalsAreNotAvailable) {
  SignalInputs in = full_inputs();
  in.inputs = kInAccel | kInGyro | kInCurrent | kInSpeedLeft | kInSpeedRight;  // a Husky-like set
  double s[kNumSignals];
  compute_signals(in, constants(), s);
  EXPECT_EQ(s[kFx], 0.0);
  EXPECT_EQ(s[kMu3], 0.0);
  EXPECT_EQ(s[kElecPower], 0.0);
  const uint32_t m = signals_from_inputs(in.inputs);
  EXPECT_EQ(__builtin_popcount(m), 9);  // S4, S6..S11, S18, S19
  EXPECT_TRUE(m & (1u << kSpeedDevNorm));
  EXPECT_FALSE(m & (1u << kMechPower));
  EXPECT_EQ(inputs_for_signals(m) & ~in.inputs, 0u);
}

TEST(Signals, FeatureNamesRoundTrip) {
  char name[8];
  for (int f = 0; f < kNumFeatures; ++f) {
    feature_name(f, name);
    EXPECT_EQ(parse_feature_name(name), f) << name;
  }
  EXPECT_EQ(parse_feature_name("S21M1"), -1);
  EXPECT_EQ(parse_feature_name("S3M5"), -1);
  EXPECT_EQ(parse_feature_name("S3M2x"), -1);
  feature_name(16 * 4 + 1, name);
  EXPECT_STREQ(name, "S17M2");
}
