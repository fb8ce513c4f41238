#include "polibot/proprio/signals.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

#include "polibot/proprio/crc32.hpp"

namespace polibot::proprio {
namespace {
constexpr uint32_t LC = kInLoadCell;
const SignalInfo kSignals[kNumSignals] = {
    {"S1", "F_x", "N", "load cell AxleForceX (W3)", LC},
    {"S2", "F_z", "N", "load cell AxleForceZ (W3)", LC},
    {"S3", "T_d", "N*m", "load cell DriveTorque (left sprocket)", LC},
    {"S4", "C_d", "A", "left motor current", kInCurrent},
    {"S5", "PWM_d", "-", "left motor PWM duty", kInPwm},
    {"S6", "a_x", "m/s^2", "IMU AccelX", kInAccel},
    {"S7", "a_y", "m/s^2", "IMU AccelY", kInAccel},
    {"S8", "a_z", "m/s^2", "IMU AccelZ", kInAccel},
    {"S9", "gyro_x", "rad/s", "IMU GyroX", kInGyro},
    {"S10", "gyro_y", "rad/s", "IMU GyroY", kInGyro},
    {"S11", "gyro_z", "rad/s", "IMU GyroZ", kInGyro},
    {"S12", "P_M", "W", "T_d*w_L (3.9)", LC | kInSpeedLeft},
    {"S13", "P_E", "W", "eta*V_d*PWM_d*C_d (3.10)", kInPwm | kInCurrent | kInBusVoltage},
    {"S14", "dx", "m", "(T_d-F_x*R)/F_z, R=R_N-F_z/k_z (3.11,3.12)", LC},
    {"S15", "mu_1", "-", "F_x/F_z (3.13)", LC},
    {"S16", "mu_2", "-", "T_d/(F_z*R) (3.14)", LC},
    {"S17", "mu_3", "-", "C_d*k_T/(F_z*R) (3.15)", LC | kInCurrent},
    {"S18", "SD", "rad/s", "|w_L-w_mean| (3.16)", kInSpeedLeft | kInSpeedRight},
    {"S19", "SD_n", "-", "(w_L-w_mean)/w_mean (3.17)", kInSpeedLeft | kInSpeedRight},
    {"S20", "z", "m", "R*(1-cos(2*dx/R)) (3.18)", LC},
};
double finite_or_zero(double v, uint32_t& flags) {
  if (std::isfinite(v)) return v;
  flags |= kFlagOutOfRange;
  return 0.0;
}
}  // namespace

const SignalInfo& signal_info(int i) { return kSignals[i]; }

void feature_name(int f, char out[8]) {
  const bool spectral = is_spectral_feature(f);
  const int per = spectral ? kNumSpectral : kNumMoments;
  const int local = spectral ? f - kNumMomentFeatures : f;
  const unsigned i = static_cast<unsigned>(local / per + 1) % 100u;
  const unsigned j = static_cast<unsigned>(local % per + 1) % 10u;
  std::snprintf(out, 8, spectral ? "S%uF%u" : "S%uM%u", i, j);
}

int parse_feature_name(const char* s) {
  int i = 0, j = 0;
  char kind = 0, tail = 0;
  if (std::sscanf(s, "S%d%c%d%c", &i, &kind, &j, &tail) != 3) return -1;
  if (i < 1 || i > kNumSignals) return -1;
  if (kind == 'M' && j >= 1 && j <= kNumMoments) return (i - 1) * kNumMoments + (j - 1);
  if (kind == 'F' && j >= 1 && j <= kNumSpectral)
    return kNumMomentFeatures + (i - 1) * kNumSpectral + (j - 1);
  return -1;
}

uint32_t signals_from_inputs(uint32_t inputs) {
  uint32_t m = 0;
  for (int i = 0; i < kNumSignals; ++i)
    if ((kSignals[i].inputs & inputs) == kSignals[i].inputs) m |= 1u << i;
  return m;
}

uint32_t inputs_for_signals(uint32_t signal_mask) {
  uint32_t in = 0;
  for (int i = 0; i < kNumSignals; ++i)
    if (signal_mask & (1u << i)) in |= kSignals[i].inputs;
  return in;
}

uint32_t signal_table_crc() {
  Crc32 crc;
  for (const SignalInfo& s : kSignals) {
    crc.update(s.id, std::strlen(s.id) + 1);
    crc.update(s.unit, std::strlen(s.unit) + 1);
    crc.update(s.formula, std::strlen(s.formula) + 1);
    crc.update(&s.inputs, sizeof s.inputs);
  }
  return crc.value();
}

uint32_t compute_signals(const SignalInputs& in, const VehicleConstants& k,
                         double out[kNumSignals]) {
  uint32_t flags = 0;
  for (int i = 0; i < kNumSignals; ++i) out[i] = 0.0;
  const uint32_t have = in.inputs;
  const double fx = finite_or_zero(in.fx_n, flags), fz = finite_or_zero(in.fz_n, flags);
  const double td = finite_or_zero(in.td_nm, flags);
  const double cd = finite_or_zero(in.current_a, flags), pwm = finite_or_zero(in.pwm, flags);
  const double vd = finite_or_zero(in.bus_v, flags);
  const double wl = finite_or_zero(in.speed_rad_s[0], flags);
  const double wr = finite_or_zero(in.speed_rad_s[1], flags);
  if (have & kInLoadCell) {
    out[kFx] = fx;
    out[kFz] = fz;
    out[kTd] = td;
  }
  if (have & kInCurrent) out[kCurrent] = cd;
  if (have & kInPwm) out[kPwm] = pwm;
  if (have & kInAccel)
    for (int a = 0; a < 3; ++a) out[kAx + a] = finite_or_zero(in.accel_m_s2[a], flags);
  if (have & kInGyro)
    for (int a = 0; a < 3; ++a) out[kGyroX + a] = finite_or_zero(in.gyro_rad_s[a], flags);

  if ((have & (kInLoadCell | kInSpeedLeft)) == (kInLoadCell | kInSpeedLeft))
    out[kMechPower] = td * wl;  // P_M = T_d * w, Eq. 3.9
  if ((have & (kInPwm | kInCurrent | kInBusVoltage)) == (kInPwm | kInCurrent | kInBusVoltage))
    out[kElecPower] = k.motor_efficiency * vd * pwm * cd;  // P_E = eta V_d PWM_d C_d, Eq. 3.10

  if (have & kInLoadCell) {
    // F_z is a compressive wheel load (> 0). A lifted wheel makes the ratios meaningless: floor
    // the denominator (no inf/NaN) and flag the sample so its window is not classified.
    double fz_d = fz;
    if (fz_d < k.fz_min_n) {
      fz_d = k.fz_min_n;
      flags |= kFlagOutOfRange;
    }
    double r = k.sprocket_radius_m - fz_d / k.track_vertical_stiffness_n_m;  // R, Eq. 3.12
    if (r < 0.5 * k.sprocket_radius_m) {
      r = 0.5 * k.sprocket_radius_m;
      flags |= kFlagOutOfRange;
    }
    const double dx = (td - fx * r) / fz_d;  // dx, Eq. 3.11
    out[kForceOffset] = dx;
    out[kMu1] = fx / fz_d;        // mu_1, Eq. 3.13
    out[kMu2] = td / (fz_d * r);  // mu_2, Eq. 3.14 (T_x -> sprocket T_d)
    if (have & kInCurrent) out[kMu3] = cd * k.torque_per_amp_nm_a / (fz_d * r);  // Eq. 3.15
    out[kSinkage] = r * (1.0 - std::cos(2.0 * dx / r));                          // z, Eq. 3.18
  }
  if ((have & (kInSpeedLeft | kInSpeedRight)) == (kInSpeedLeft | kInSpeedRight)) {
    const double wm = 0.5 * (wl + wr);    // mean over the two sprockets
    out[kSpeedDev] = std::fabs(wl - wm);  // SD, Eq. 3.16
    if (std::fabs(wm) >= k.speed_min_rad_s) {
      out[kSpeedDevNorm] = (wl - wm) / wm;  // SD_n, Eq. 3.17
    } else {
      flags |= kFlagNotMoving;  // SD_n undefined at rest: 0, and the window is not classified
    }
  }
  return flags;
}

}  // namespace polibot::proprio
