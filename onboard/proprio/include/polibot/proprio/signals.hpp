#pragma once
// The 20 proprioceptive signals of thesis Tables 3.3 (direct, S1..S11) and 3.4 (indirect, S12..S20,
// Eqs. 3.9-3.18), mapped to Polibot's sensors (CAN frames of docs/CONVENTIONS.md). Pure functions,
// no allocation, never NaN/inf: a denominator that would vanish is floored and the sample flagged.
//
// Id   Symbol  Unit   Formula / source                                   Inputs
// S1   F_x     N      load cell AxleForceX (front-left road wheel W3)    load cell
// S2   F_z     N      load cell AxleForceZ (W3)                          load cell
// S3   T_d     N*m    load cell DriveTorque (left sprocket shaft)        load cell
// S4   C_d     A      left motor current (MC_L_STATUS2 Current)          current
// S5   PWM_d   -      left motor PWM duty (-1..1)                        pwm
// S6-8 a_x,y,z m/s^2  IMU specific force, body frame                     accel
// S9-11 gyro   rad/s  IMU angular rate x (roll), y (pitch), z (yaw)      gyro
// S12  P_M     W      T_d * w_L                              Eq. 3.9     load cell, speed L
// S13  P_E     W      eta * V_d * PWM_d * C_d                Eq. 3.10    pwm, current, bus V
// S14  dx      m      (T_d - F_x R) / F_z,  R = R_N - F_z/k_z Eqs. 3.11-3.12  load cell
// S15  mu_1    -      F_x / F_z                              Eq. 3.13    load cell
// S16  mu_2    -      T_d / (F_z R)                          Eq. 3.14    load cell
// S17  mu_3    -      C_d k_T / (F_z R)                      Eq. 3.15    load cell, current
// S18  SD      rad/s  |w_L - w_mean|, w_mean = (w_L + w_R)/2 Eq. 3.16    speed L, speed R
// S19  SD_n    -      (w_L - w_mean) / w_mean                Eq. 3.17    speed L, speed R
// S20  z       m      R (1 - cos(2 dx / R))                  Eq. 3.18    load cell
// w_L, w_R: left/right sprocket speeds (rad/s) = motor shaft speed / gear ratio. For the tracked
// rover the thesis' "average of the four wheels" becomes the average of the two sprockets, and the
// "wheel" of Eqs. 3.11-3.18 is the left drive sprocket (the one whose shaft torque is measured),
// with R_N its pitch radius and k_z the vertical stiffness of the track under the load-cell wheel.
// k_T = motor torque constant * gear ratio * gearbox efficiency (sprocket torque per motor amp).
#include <cstdint>

namespace polibot::proprio {

inline constexpr int kNumSignals = 20;
inline constexpr int kNumMoments = 4;  // mean, std deviation, skewness, kurtosis (Eqs. 3.19-3.22)
inline constexpr int kNumMomentFeatures = kNumSignals * kNumMoments;  // SiMj -> (i-1)*4 + (j-1)
// Spectral shape per signal (spectral_features.hpp): 5 log band powers, centroid, roll-off,
// zero-crossing rate. SiFj -> kNumMomentFeatures + (i-1)*8 + (j-1). Not in the thesis (it uses the
// moments only); added because terrain texture is mostly in the vibration spectrum.
inline constexpr int kNumSpectral = 8;
inline constexpr int kNumFeatures = kNumMomentFeatures + kNumSignals * kNumSpectral;  // 240
static_assert(kNumFeatures <= 256, "feature index is a u8 in the model file");
// Signal (0..kNumSignals-1) of feature index f.
constexpr int feature_signal(int f) {
  return f < kNumMomentFeatures ? f / kNumMoments : (f - kNumMomentFeatures) / kNumSpectral;
}
constexpr bool is_spectral_feature(int f) { return f >= kNumMomentFeatures; }

enum Signal : int {
  kFx = 0,
  kFz,
  kTd,
  kCurrent,
  kPwm,
  kAx,
  kAy,
  kAz,
  kGyroX,
  kGyroY,
  kGyroZ,
  kMechPower,
  kElecPower,
  kForceOffset,
  kMu1,
  kMu2,
  kMu3,
  kSpeedDev,
  kSpeedDevNorm,
  kSinkage
};

// Raw inputs a signal can need (bit mask).
enum Input : uint32_t {
  kInLoadCell = 1u << 0,    // F_x, F_z, T_d
  kInCurrent = 1u << 1,     // left motor current
  kInPwm = 1u << 2,         // left PWM duty
  kInBusVoltage = 1u << 3,  // left bus voltage
  kInSpeedLeft = 1u << 4,   // left sprocket speed
  kInSpeedRight = 1u << 5,  // right sprocket speed
  kInAccel = 1u << 6,
  kInGyro = 1u << 7,
};
inline constexpr uint32_t kAllInputs = 0xFFu;

struct SignalInfo {
  const char* id;      // "S1".."S20"
  const char* symbol;  // thesis symbol
  const char* unit;
  const char* formula;  // short formula / source
  uint32_t inputs;      // Input bits needed
};
// i in [0, kNumSignals).
const SignalInfo& signal_info(int i);
// "SiMj" (moment j) or "SiFj" (spectral feature j) name of feature index f in [0, kNumFeatures).
void feature_name(int f, char out[8]);
// Parses "SiMj" / "SiFj"; returns -1 if malformed.
int parse_feature_name(const char* s);
// Signals computable from a set of inputs (bit i = signal i).
uint32_t signals_from_inputs(uint32_t inputs);
// Inputs needed by a set of signals.
uint32_t inputs_for_signals(uint32_t signal_mask);
// CRC-32 of the signal table (ids, units, formulas, inputs): a model trained against another
// definition of the signals is refused.
uint32_t signal_table_crc();

// Constants of the signal formulas (from the parameter file; see params/proprio.yaml).
struct VehicleConstants {
  double sprocket_radius_m = 0.1;             // R_N, Eq. 3.12 (sprocket pitch radius)
  double track_vertical_stiffness_n_m = 1e6;  // k_z, Eq. 3.12
  double motor_efficiency = 0.85;             // eta, Eq. 3.10
  double torque_per_amp_nm_a = 1.0;           // k_T, Eq. 3.15 (at the sprocket)
  double fz_min_n = 5.0;                      // below: F_z denominators floored, sample flagged
  double speed_min_rad_s = 0.05;              // |w_mean| below: SD_n = 0, sample "not moving"
};

// One synchronous sample of the raw inputs (SI units).
struct SignalInputs {
  double fx_n = 0, fz_n = 0, td_nm = 0;
  double current_a = 0, pwm = 0, bus_v = 0;  // left motor controller
  double speed_rad_s[2] = {0, 0};            // left, right sprocket speed
  double accel_m_s2[3] = {0, 0, 0};
  double gyro_rad_s[3] = {0, 0, 0};
  uint32_t inputs = 0;  // Input bits that hold fresh values in this sample
};

enum SignalFlag : uint32_t {
  kFlagOutOfRange = 1u << 0,  // non-finite input or F_z below fz_min (divisions meaningless)
  kFlagNotMoving = 1u << 1,   // |w_mean| below speed_min
};

// Computes the 20 signals; signals whose inputs are absent are 0. Returns SignalFlag bits.
uint32_t compute_signals(const SignalInputs& in, const VehicleConstants& k,
                         double out[kNumSignals]);

}  // namespace polibot::proprio
