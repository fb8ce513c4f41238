// Simulator behaviour tests (issue 3): determinism, straight driving at the commanded speed,
// command watchdog, suspension vs locked on the bump, material signatures, CAN output decodes,
// allocation-free steady-state step, the terrain patch spread over steps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "polibot/can/polibot_codec.hpp"
#include "polibot/can_bus/can_transport.hpp"
#include "polibot/core/alloc_counter.hpp"
#include "polibot/msgs/channels.hpp"
#include "polibot/sim/simulation.hpp"

using namespace polibot;

namespace {

const std::string kScenarios = POLIBOT_SOURCE_DIR "/sim/scenarios/";

sim::SimParams params() { return sim::load_sim_params(sim::default_params_path()); }

struct VectorSink final : core::CanSink {
  std::vector<can::CanFrame> frames;
  bool send(const can::CanFrame& f) override {
    frames.push_back(f);
    return true;
  }
};
struct NullCanSink final : core::CanSink {
  uint64_t n = 0;
  bool send(const can::CanFrame&) override {
    ++n;
    return true;
  }
};
struct NullMessageSink final : core::MessageSink {
  uint64_t n = 0;
  void publish_raw(const char*, const uint8_t*, int, int64_t) override { ++n; }
};
struct LogSink final : core::CanSink {
  can_bus::CandumpLogWriter* log;
  bool send(const can::CanFrame& f) override { return log->write(f); }
};

sim::Scenario scenario(const std::string& name, double duration_s) {
  sim::Scenario s = sim::load_scenario(kScenarios + name + ".yaml");
  if (duration_s > 0) s.duration_s = duration_s;
  return s;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string candump_run(const std::string& path) {
  sim::Simulation s(scenario("gravel_0.1_fwd", 4.0), params());
  {
    can_bus::CandumpLogWriter log(path, "vcan0");
    LogSink sink;
    sink.log = &log;
    NullMessageSink lcm;
    while (!s.done()) s.step(&sink, &lcm);
    log.flush();
  }
  return slurp(path);
}

}  // namespace

TEST(SimDeterminism, TwoLockstepRunsGiveTheSameCandumpBytes) {
  const std::string a = candump_run(std::string(POLIBOT_BINARY_DIR) + "/sim_det_a.log");
  const std::string b = candump_run(std::string(POLIBOT_BINARY_DIR) + "/sim_det_b.log");
  ASSERT_GT(a.size(), 10000u);
  EXPECT_TRUE(a == b) << "candump logs differ";
}

TEST(SimDrive, DrivesStraightAtTheCommandedSpeedOnFlatPaved) {
  sim::Scenario sc = scenario("flat", 13.0);  // settle 1 s, then 0.1 m/s
  sim::Simulation s(sc, params());
  double x_start = 0, y0 = 0, yaw0 = 0;
  while (!s.done()) {
    s.step(nullptr, nullptr);
    if (s.now_us() == 5000000) {  // after the start transient
      double a[3], rpy[3];
      s.vehicle().hull_position(a);
      s.vehicle().hull_rpy(rpy);
      x_start = a[0];
      y0 = a[1];
      yaw0 = rpy[2];
    }
  }
  double a[3], rpy[3];
  s.vehicle().hull_position(a);
  s.vehicle().hull_rpy(rpy);
  const double v = (a[0] - x_start) / 8.0;
  // Open-loop skid steer (two independent speed loops, no heading control): a few percent of
  // heading error is what the real rover does too.
  EXPECT_NEAR(v, 0.1, 0.005) << "mean forward speed";
  EXPECT_LT(std::abs(a[1] - y0), 0.03 * (a[0] - x_start)) << "lateral drift";
  EXPECT_LT(std::abs(rpy[2] - yaw0), 2.0 * M_PI / 180.0) << "yaw drift";
}

// `drive: sprocket_speed` (the thesis's ride runs): after the ramp the sprockets turn at the
// scripted speed exactly while the rover drives off the step; the motor drive yields to the load.
namespace {
double worst_sprocket_error(bool imposed) {
  sim::Scenario sc = scenario("step", 4.0);  // settle 1 s, 0.5 m/s reached at 1.5 s, edge ~3 s
  sc.imposed_sprocket_speed = imposed;
  sim::Simulation s(sc, params());
  const double target = 0.5 / params().vehicle.sprocket_radius_m;
  double worst = 0.0;
  while (!s.done()) {
    s.step(nullptr, nullptr);
    if (s.now_us() > 1600000)
      for (int side = 0; side < 2; ++side)
        worst = std::max(worst, std::abs(s.vehicle().side(side).sprocket_speed_rad_s - target));
  }
  return worst / target;
}
}  // namespace

TEST(SimDrive, ImposedSprocketSpeedHoldsTheScriptedSpeedUnderLoad) {
  EXPECT_LT(worst_sprocket_error(true), 1e-12);
  EXPECT_GT(worst_sprocket_error(false), 1e-3);  // the firmware's speed loop does not
}

TEST(Scenario, DriveMustBeMotorOrSprocketSpeed) {
  EXPECT_TRUE(sim::load_scenario(kScenarios + "step.yaml").imposed_sprocket_speed);
  EXPECT_FALSE(sim::load_scenario(kScenarios + "flat.yaml").imposed_sprocket_speed);
  const std::string bad = testing::TempDir() + "scenario_bad_drive.yaml";
  std::ofstream(bad) << "name: bad\nduration_s: 1\nstart: {}\ndrive: wheels\n";
  EXPECT_THROW(sim::load_scenario(bad), std::exception);
}

// The lateral bristles share the friction circle with the along-track friction (vehicle.hpp,
// bristle_friction_circle): a skid-steer turn on the spot on sand (0.3 rad/s for 20 s) turns the
// rover, slowly; with the former per-direction caps it has to break the full lateral stiction and
// stays where it is.
TEST(SimDrive, TurnOnTheSpotOnSandBreaksTheLateralStictionWithinTheFrictionCircle) {
  double yaw_deg[2] = {0, 0};
  for (int circle = 0; circle < 2; ++circle) {
    sim::SimParams p = params();
    p.vehicle.bristle_friction_circle = circle == 1;
    sim::Simulation s(scenario("turn_in_place_sand", 26.0), p);
    double rpy0[3] = {0, 0, 0};
    while (!s.done()) {
      s.step(nullptr, nullptr);
      if (s.now_us() == 6000000) s.vehicle().hull_rpy(rpy0);  // the turn command starts
    }
    double rpy[3];
    s.vehicle().hull_rpy(rpy);
    yaw_deg[circle] = std::abs(std::remainder(rpy[2] - rpy0[2], 2 * M_PI)) * 180.0 / M_PI;
  }
  EXPECT_LT(yaw_deg[0], 2.0) << "per-direction caps";
  EXPECT_GT(yaw_deg[1], 10.0) << "friction circle";
}

TEST(SimDrive, WatchdogStopsTheRoverWhenCommandsStop) {
  sim::Simulation s(scenario("watchdog", 10.0), params());
  double v_driving = 0.0;
  while (!s.done()) {
    s.step(nullptr, nullptr);
    if (s.now_us() == 5500000) v_driving = s.ride().cog_vx_m_s;  // commands end at 6 s
  }
  EXPECT_GT(v_driving, 0.1);
  EXPECT_LT(std::abs(s.ride().cog_vx_m_s), 0.005);
  EXPECT_TRUE(s.motor_controller(0).faults() & can::kFaultCommandWatchdog);
  EXPECT_TRUE(s.motor_controller(1).faults() & can::kFaultCommandWatchdog);
}

namespace {
double bump_acc_rms(bool locked) {
  sim::Scenario sc = scenario("bump", -1);
  sc.locked = locked;
  sim::Simulation s(sc, params());
  std::vector<double> vz;
  const double fx = s.terrain().feature_x_m();
  while (!s.done()) {
    s.step(nullptr, nullptr);
    if (s.now_us() % 10000 == 0 && s.ride().x_a_m > fx - 0.6 && s.ride().x_a_m < fx + 0.6)
      vz.push_back(s.ride().cog_vz_m_s);
  }
  double s2 = 0;
  for (size_t i = 1; i < vz.size(); ++i) s2 += std::pow((vz[i] - vz[i - 1]) / 0.01, 2);
  return std::sqrt(s2 / std::max<size_t>(1, vz.size() - 1));
}
}  // namespace

TEST(SimSuspension, UnlockedSuspensionLowersBounceAccelerationOnTheBump) {
  const double unlocked = bump_acc_rms(false), locked = bump_acc_rms(true);
  EXPECT_GT(unlocked, 0.0);
  EXPECT_LT(unlocked, locked) << "unlocked " << unlocked << " locked " << locked;
}

namespace {
struct MaterialRun {
  double sinkage, current, slip;
};
MaterialRun material_run(const std::string& name) {
  sim::Simulation s(scenario(name, 12.0), params());
  double sink = 0, cur = 0, slip = 0;
  int n = 0;
  while (!s.done()) {
    s.step(nullptr, nullptr);
    if (s.now_us() > 6000000 && s.now_us() % 10000 == 0) {
      sink += 0.5 * (s.vehicle().side(0).sinkage_m + s.vehicle().side(1).sinkage_m);
      cur += 0.5 * (s.vehicle().side(0).current_a + s.vehicle().side(1).current_a);
      slip += 0.5 * (s.vehicle().side(0).slip + s.vehicle().side(1).slip);
      ++n;
    }
  }
  return {sink / n, cur / n, slip / n};
}
}  // namespace

TEST(SimMaterials, SandSinksDeeperAndDrawsMoreCurrentThanGravelThanPaved) {
  const MaterialRun paved = material_run("paved_0.1_fwd");
  const MaterialRun gravel = material_run("gravel_0.1_fwd");
  const MaterialRun sand = material_run("sand_0.1_fwd");
  EXPECT_LT(paved.sinkage, gravel.sinkage);
  EXPECT_LT(gravel.sinkage, sand.sinkage);
  EXPECT_LT(paved.current, gravel.current);
  EXPECT_LT(gravel.current, sand.current);
  EXPECT_LT(paved.slip, sand.slip);
}

TEST(SimCan, EveryFrameDecodesWithTheCodecAndCarriesPhysicalValues) {
  sim::Simulation s(scenario("flat", 4.0), params());
  VectorSink sink;
  while (!s.done()) s.step(&sink, nullptr);
  can::Decoder dec;
  can::DecodedFrame out;
  int accel = 0, status1 = 0, load = 0, cmd = 0, heartbeats = 0;
  double az = 0, fz = 0;
  for (const auto& f : sink.frames) {
    ASSERT_EQ(dec.decode(f, out), can::Reject::None) << std::hex << f.id;
    if (out.kind == can::FrameKind::ImuAccel) {
      ++accel;
      az += out.accel.accel_m_s2[2];
    }
    if (out.kind == can::FrameKind::MotorStatus1) ++status1;
    if (out.kind == can::FrameKind::LoadCell) {
      ++load;
      fz += out.load_cell.axle_force_z_n;
    }
    if (out.kind == can::FrameKind::MotorCommand) ++cmd;
    if (out.kind == can::FrameKind::Heartbeat) ++heartbeats;
  }
  EXPECT_NEAR(accel, 400, 2);    // 100 Hz over 4 s
  EXPECT_NEAR(status1, 800, 4);  // left + right
  EXPECT_NEAR(load, 400, 2);
  EXPECT_GT(cmd, 20);
  EXPECT_GE(heartbeats, 16);
  EXPECT_NEAR(az / accel, 9.81, 0.3);  // specific force incl. gravity, body z up
  EXPECT_GT(fz / load, 20.0);          // W3 carries load
}

TEST(SimRealtime, SteadyStateStepDoesNotAllocate) {
  sim::Simulation s(scenario("flat", 6.0), params());
  NullCanSink can;
  NullMessageSink lcm;
  for (int i = 0; i < 3000; ++i) s.step(&can, &lcm);  // past settle, start and first messages
  core::AllocationScope scope;
  for (int i = 0; i < 2000; ++i) s.step(&can, &lcm);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(lcm.n, 0u);
}

// Realtime spreads the 2 Hz terrain patch over steps (set_patch_rows_per_step): the same patch
// messages, byte for byte and in the same order, each published some steps after the step it came
// due in (whose stamp it keeps), and the steady-state step stays heap-free.
struct PatchCapture final : core::MessageSink {
  std::vector<std::pair<std::string, std::vector<uint8_t>>> patches;
  std::vector<int64_t> published_at_step;
  int64_t step = 0;
  void publish_raw(const char* ch, const uint8_t* d, int n, int64_t) override {
    if (std::strcmp(ch, msgs::kTerrainPatch) != 0 && std::strcmp(ch, msgs::kTerrainPatchDelta) != 0)
      return;
    patches.emplace_back(ch, std::vector<uint8_t>(d, d + n));
    published_at_step.push_back(step);
  }
};

PatchCapture patch_run(int rows_per_step) {
  sim::Simulation s(scenario("flat", 6.0), params());
  s.set_patch_rows_per_step(rows_per_step);
  NullCanSink can;
  PatchCapture lcm;
  while (!s.done()) {
    s.step(&can, &lcm);
    ++lcm.step;
  }
  return lcm;
}

TEST(SimPatch, SpreadOverStepsPublishesTheSamePatchesLater) {
  const PatchCapture inline_run = patch_run(0), spread = patch_run(4);
  ASSERT_GE(inline_run.patches.size(), 10u);
  // the last patch may come due too close to the end to be finished
  ASSERT_GE(spread.patches.size() + 1, inline_run.patches.size());
  ASSERT_LE(spread.patches.size(), inline_run.patches.size());
  for (size_t i = 0; i < spread.patches.size(); ++i) {
    EXPECT_EQ(spread.patches[i], inline_run.patches[i]) << "patch " << i;
    // 160 rows at 4 a step, the encoding at 16 rows a step, then the send: >= 40 steps later
    EXPECT_GE(spread.published_at_step[i], inline_run.published_at_step[i] + 40) << i;
  }
}

TEST(SimPatch, SpreadPatchStepIsHeapFree) {
  sim::Simulation s(scenario("flat", 6.0), params());
  s.set_patch_rows_per_step(4);
  NullCanSink can;
  NullMessageSink lcm;
  for (int i = 0; i < 3000; ++i) s.step(&can, &lcm);
  core::AllocationScope scope;
  for (int i = 0; i < 2000; ++i) s.step(&can, &lcm);  // 4 patches: sampling, encoding, sends
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(s.patch_catchups(), 0);
}

// The ditch with the suspension locked, 3 s to settle, then to the end heap-free with a finite
// hull; each step after the settling: on_step(sim, hull z).
static void locked_ditch_run(const sim::SimParams& p, double duration_s,
                             const std::function<void(const sim::Simulation&, double)>& on_step) {
  sim::Scenario sc = scenario("ditch", duration_s);
  sc.locked = true;
  sim::Simulation s(sc, p);
  NullCanSink can;
  NullMessageSink lcm;
  while (s.now_us() < 3000000) s.step(&can, &lcm);  // 3 s whatever the scenario's physics step
  core::AllocationScope scope;
  while (!s.done()) {
    s.step(&can, &lcm);
    double a[3];
    s.vehicle().hull_position(a);
    ASSERT_TRUE(std::isfinite(a[2]));
    on_step(s, a[2]);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

// Issue 15, span_taut_string: on flat ground the taut spans carry (almost) nothing, so the rest
// pose is the default model's; over the ditch edge the spans carry load and the belt detour
// raises the tension; the step stays heap-free.
TEST(SimTautSpans, FlatPoseUnchangedEdgeCarriedHeapFree) {
  sim::SimParams taut = params();
  taut.vehicle.span_taut_string = true;
  double z[2];
  for (int k = 0; k < 2; ++k) {
    sim::Simulation s(scenario("static", 3.0), k == 0 ? params() : taut);
    while (!s.done()) s.step(nullptr, nullptr);
    double a[3];
    s.vehicle().hull_position(a);
    z[k] = a[2];
  }
  EXPECT_NEAR(z[1], z[0], 0.0005);  // 0.5 mm
  // Locked over the ditch: the rigid rover rests on the edges through its spans; the detour of
  // the belt over an edge raises the slack-side tension above the default model's.
  double t_max[2] = {};
  for (int k = 0; k < 2; ++k)
    locked_ditch_run(k == 0 ? params() : taut, 20.0, [&](const sim::Simulation& s, double) {
      t_max[k] = std::max(t_max[k], s.vehicle().side(0).tension_n[1]);
    });
  std::printf("locked ditch: max slack-side tension default %.0f N, taut spans %.0f N\n", t_max[0],
              t_max[1]);
  EXPECT_GT(t_max[1], t_max[0]);
}

// RMS of the CoG's 100 Hz vertical-velocity differences over a run of the bump (the locked
// suspension) at physics step dt, from 2 s (at speed) to the end.
static double locked_bump_ba_rms(double dt) {
  sim::Scenario sc = scenario("bump", -1.0);
  sc.locked = true;
  sc.physics_dt_s = dt;
  sim::Simulation s(sc, params());
  double prev = 0.0, sum2 = 0.0, sum = 0.0;
  int n = 0;
  while (!s.done()) {
    s.step(nullptr, nullptr);
    if (s.now_us() % 10000 != 0) continue;
    const double vz = s.ride().cog_vz_m_s, a = (vz - prev) / 0.01;
    prev = vz;
    if (s.now_us() <= 2000000) continue;
    sum += a;
    sum2 += a * a;
    ++n;
  }
  return std::sqrt(sum2 / n - (sum / n) * (sum / n));
}

// The explicit cap on contact damping (0.4 m/dt of the carrier) protects a free light arm; a
// locked arm is part of the rigid vehicle, so a locked run is not capped and its 1 ms result
// agrees with the 0.25 ms one (with the arm's cap the 1 ms bump BA was 17 % high).
TEST(SimLocked, ContactDampingIsNotCappedByTheArm) {
  const double coarse = locked_bump_ba_rms(0.001), fine = locked_bump_ba_rms(0.00025);
  EXPECT_GT(fine, 1.0);  // the bump excites the locked hull (thesis 2.67 m/s^2)
  EXPECT_NEAR(coarse / fine, 1.0, 0.05) << coarse << " vs " << fine;
}

// Issue 15, locked_belt_fixed_loop: a locked run is exactly one with taut spans and no envelope
// ramps (bit for bit), an unlocked run exactly the default's; over the ditch the locked hull,
// no longer held up by the ramp behind the first edge, pivots on it and drops lower.
TEST(SimFixedLoop, LockedRunIsTautWithoutRampsUnlockedUntouched) {
  sim::SimParams loop = params();
  loop.vehicle.locked_belt_fixed_loop = true;
  sim::SimParams same = params();
  same.vehicle.span_taut_string = true;
  same.vehicle.belt_envelope_slope = 0.0;
  const sim::SimParams def = params();
  std::vector<double> z[3];
  const sim::SimParams* ps[3] = {&loop, &same, &def};
  for (int k = 0; k < 3; ++k) {
    // the run counts heap allocations around its steps: room for every step of the 16 s
    z[k].reserve(static_cast<size_t>(16.0 / scenario("ditch", 16.0).physics_dt_s) + 1);
    locked_ditch_run(*ps[k], 16.0, [&](const sim::Simulation&, double hz) { z[k].push_back(hz); });
  }
  EXPECT_EQ(z[0], z[1]);
  ASSERT_FALSE(z[2].empty());
  EXPECT_LT(*std::min_element(z[0].begin(), z[0].end()),
            *std::min_element(z[2].begin(), z[2].end()) - 0.005);
  std::vector<double> u[2];
  for (int k = 0; k < 2; ++k) {
    sim::Simulation s(scenario("ditch", 12.0), k == 0 ? loop : def);
    while (!s.done()) {
      s.step(nullptr, nullptr);
      double a[3];
      s.vehicle().hull_position(a);
      u[k].push_back(a[2]);
    }
  }
  EXPECT_EQ(u[0], u[1]);
}

// Issue 15, belt_wrap_from_load: the belt under a wheel leaves the ditch's first edge (x 3.0 m,
// 65 mm deep) at the angle a with sin a = q: level with the corner for an unloaded wheel (q 0),
// down the wall for q 1, tan a x distance in between; the default terrain keeps its fixed 0.6.
TEST(SimBeltWrap, RampUnderAWheelFollowsItsLoad) {
  const sim::SimParams p = params();
  core::ParamReader root = core::ParamReader::from_file(kScenarios + "ditch.yaml");
  core::ParamReader tr = root.child("terrain");
  const sim::Terrain t =
      sim::Terrain::from_params(tr, p.materials, 1, p.vehicle.belt_bridge_m,
                                p.vehicle.belt_envelope_slope, sim::kBeltWrapLevels);
  const double x = 3.1, y = 0.0, rough = t.height(x, y) - t.base_height(x, y);
  EXPECT_NEAR(t.wheel_height_wrapped(x, y, 0.0) - rough, 0.0, 1e-6);     // held level
  EXPECT_NEAR(t.wheel_height_wrapped(x, y, 1.0) - rough, -0.065, 1e-6);  // wraps the wall
  EXPECT_NEAR(t.wheel_height_wrapped(x, y, 0.5) - rough, -0.1 * std::tan(std::asin(0.5)), 0.0015);
  // Monotone in q: a harder-pressed wheel never rests higher.
  for (int k = 1; k <= 20; ++k)
    EXPECT_LE(t.wheel_height_wrapped(x, y, k / 20.0), t.wheel_height_wrapped(x, y, (k - 1) / 20.0));
}

// ...and in the vehicle: locked over the ditch the wheels that lose their load as the rigid rover
// tips are held up by the straight belt, so the hull dips less than with the fixed 0.6 ramps
// (measured 2026-12-23: that is also why the option makes the locked ditch smoother, not
// rougher, sim/README.md); heap-free and finite.
TEST(SimBeltWrap, LockedDitchHullHeldUpByTheBeltHeapFree) {
  double z_min[3] = {1e9, 1e9, 1e9};
  for (int k = 0; k < 3; ++k) {
    sim::SimParams p = params();
    p.vehicle.belt_wrap_from_load = k > 0;
    p.vehicle.belt_wrap_time_s = k == 2 ? 0.0 : p.vehicle.belt_wrap_time_s;  // 2: solved
    locked_ditch_run(p, 16.0,
                     [&](const sim::Simulation&, double z) { z_min[k] = std::min(z_min[k], z); });
  }
  std::printf("locked ditch: lowest hull z default %.4f m, wrap lagged %.4f m, solved %.4f m\n",
              z_min[0], z_min[1], z_min[2]);
  EXPECT_GT(z_min[1], z_min[0] + 0.003);
  EXPECT_GT(z_min[2], z_min[0] + 0.003);
}

// Issue 16 ("a CAN node silent"): the silenced node's frames (data and heartbeat) are not sent in
// the window, every other node's are, and the node is back on the bus after it.
TEST(SimFault, SilencedCanNodeSendsNoFramesInItsWindowOnly) {
  sim::Simulation s(scenario("flat", 4.0), params());
  sim::CanSilence silence;
  ASSERT_TRUE(sim::parse_can_node("imu", silence.node));
  EXPECT_FALSE(sim::parse_can_node("gps", silence.node));
  silence.from_us = 1500000;
  silence.until_us = 2500000;
  s.set_can_silence(silence);
  VectorSink sink;
  while (!s.done()) s.step(&sink, nullptr);
  int imu_in = 0, imu_before = 0, imu_after = 0, status1_in = 0;
  for (const auto& f : sink.frames) {
    const bool in = f.timestamp_us >= silence.from_us && f.timestamp_us < silence.until_us;
    const bool imu = f.id == can::kIdImuAccel || f.id == can::kIdImuGyro ||
                     f.id == can::kIdHeartbeatBase + can::kNodeImu;
    if (imu && in) ++imu_in;
    if (imu && f.timestamp_us < silence.from_us) ++imu_before;
    if (imu && f.timestamp_us >= silence.until_us) ++imu_after;
    if (in && f.id == can::kIdMcStatus1Left) ++status1_in;
  }
  EXPECT_EQ(imu_in, 0);
  EXPECT_GT(imu_before, 250);  // accel + gyro at 100 Hz for 1.5 s
  EXPECT_GT(imu_after, 250);
  EXPECT_NEAR(status1_in, 100, 2);  // the motor controllers are not affected
  EXPECT_GE(s.frames_silenced(), 200u);
}

// Issue 17: the shipped YAML is the one source of the simulator's numbers; a header default that
// disagrees with it (solver_iterations was 20 in vehicle.hpp, 10 in the YAML) would give a
// different simulator to a library user who starts from SimParams{}.
TEST(SimParams, HeaderDefaultsEqualTheShippedYaml) {
  const sim::SimParams y = params();
  const sim::SimParams d{};
  const sim::VehicleModelParams &yv = y.vehicle, &dv = d.vehicle;
#define POLIBOT_EXPECT_SAME(field) EXPECT_EQ(d.field, y.field) << #field
#define POLIBOT_EXPECT_SAME_V(field) EXPECT_EQ(dv.field, yv.field) << "vehicle." #field
  POLIBOT_EXPECT_SAME_V(total_mass_kg);
  for (int i = 0; i < 3; ++i) POLIBOT_EXPECT_SAME_V(inertia_kg_m2[i]);
  for (int i = 0; i < 4; ++i) POLIBOT_EXPECT_SAME_V(arm_mass_kg[i]);
  POLIBOT_EXPECT_SAME_V(arm_gyration_m);
  POLIBOT_EXPECT_SAME_V(spring_damping_n_s_m);
  for (int i = 0; i < 3; ++i) POLIBOT_EXPECT_SAME_V(spring_preload_n[i]);
  POLIBOT_EXPECT_SAME_V(spring_min_length_fraction);
  EXPECT_NEAR(dv.max_arm_travel_rad, yv.max_arm_travel_rad, 1e-12);  // YAML in degrees
  POLIBOT_EXPECT_SAME_V(belt_stiffness_n_m);
  POLIBOT_EXPECT_SAME_V(belt_pretension_n);
  POLIBOT_EXPECT_SAME_V(belt_mass_kg);
  POLIBOT_EXPECT_SAME_V(sprocket_radius_m);
  POLIBOT_EXPECT_SAME_V(span_modulus_max_n_m2);
  POLIBOT_EXPECT_SAME_V(span_taut_string);
  POLIBOT_EXPECT_SAME_V(locked_belt_fixed_loop);
  POLIBOT_EXPECT_SAME_V(contact_damping_time_s);
  POLIBOT_EXPECT_SAME_V(belt_bridge_m);
  POLIBOT_EXPECT_SAME_V(belt_envelope_slope);
  POLIBOT_EXPECT_SAME_V(belt_wrap_from_load);
  POLIBOT_EXPECT_SAME_V(belt_wrap_sides);
  POLIBOT_EXPECT_SAME_V(belt_wrap_time_s);
  POLIBOT_EXPECT_SAME_V(bristle_stiffness_n_m);
  POLIBOT_EXPECT_SAME_V(bristle_damping_n_s_m);
  POLIBOT_EXPECT_SAME_V(wheel_samples);
  POLIBOT_EXPECT_SAME_V(span_samples);
  POLIBOT_EXPECT_SAME_V(solver_iterations);
  POLIBOT_EXPECT_SAME_V(implicit_arms);
  POLIBOT_EXPECT_SAME_V(shoe_pitch_m);
  POLIBOT_EXPECT_SAME_V(sprocket_teeth);
  POLIBOT_EXPECT_SAME_V(belt_base_thickness_m);
  POLIBOT_EXPECT_SAME_V(motor.kt_nm_a);
  POLIBOT_EXPECT_SAME_V(motor.ke_v_s_rad);
  POLIBOT_EXPECT_SAME_V(motor.resistance_ohm);
  POLIBOT_EXPECT_SAME_V(motor.gear_ratio);
  POLIBOT_EXPECT_SAME_V(motor.efficiency);
  POLIBOT_EXPECT_SAME_V(motor.rotor_inertia_kg_m2);
  POLIBOT_EXPECT_SAME_V(motor.coulomb_friction_nm);
  POLIBOT_EXPECT_SAME_V(motor.viscous_friction_nm_s);
  POLIBOT_EXPECT_SAME(battery_voltage_v);
  POLIBOT_EXPECT_SAME(battery_resistance_ohm);
  POLIBOT_EXPECT_SAME(ambient_temperature_c);
  POLIBOT_EXPECT_SAME(motor_thermal_resistance_k_w);
  POLIBOT_EXPECT_SAME(motor_thermal_time_s);
  POLIBOT_EXPECT_SAME(watchdog_timeout_s);
  POLIBOT_EXPECT_SAME(sensor_rate_hz);
  POLIBOT_EXPECT_SAME(pose_rate_hz);
  POLIBOT_EXPECT_SAME(patch_rate_hz);
  POLIBOT_EXPECT_SAME(patch_size_m);
  POLIBOT_EXPECT_SAME(noise.accel_noise_m_s2);
  POLIBOT_EXPECT_SAME(noise.accel_bias_m_s2);
  POLIBOT_EXPECT_SAME(noise.gyro_noise_rad_s);
  POLIBOT_EXPECT_SAME(noise.gyro_bias_rad_s);
  POLIBOT_EXPECT_SAME(noise.current_noise_a);
  POLIBOT_EXPECT_SAME(noise.current_bias_a);
  POLIBOT_EXPECT_SAME(noise.voltage_noise_v);
  POLIBOT_EXPECT_SAME(noise.force_noise_n);
  POLIBOT_EXPECT_SAME(noise.force_bias_n);
  POLIBOT_EXPECT_SAME(noise.torque_noise_nm);
  POLIBOT_EXPECT_SAME(noise.torque_bias_nm);
  POLIBOT_EXPECT_SAME(noise.pose_noise_m);
  POLIBOT_EXPECT_SAME(noise.pose_yaw_noise_rad);
  for (int i = 0; i < 3; ++i) POLIBOT_EXPECT_SAME(noise.imu_position_m[i]);
#undef POLIBOT_EXPECT_SAME
#undef POLIBOT_EXPECT_SAME_V
}

// A scenario that brings its site: planner_params resolved against the scenario file (absolute),
// "" when absent, a missing file an error naming the key; the dtm terrain's map files as the
// site's tools see them (relative -> the scenario's folder, ${POLIBOT_MAP_DIR} kept).
TEST(Scenario, PlannerParamsAndSiteMapFiles) {
  const std::string fixtures = POLIBOT_SOURCE_DIR "/tests/fixtures/site/";
  const sim::Scenario flat = sim::load_scenario(fixtures + "site_flat.yaml");
  EXPECT_EQ(flat.planner_params_path, fixtures + "planner_site.yaml");
  EXPECT_EQ(flat.site_dtm_file, "");
  EXPECT_EQ(sim::load_scenario(kScenarios + "flat.yaml").planner_params_path, "");
  const sim::Scenario dtm = sim::load_scenario(fixtures + "site_dtm.yaml");
  EXPECT_EQ(dtm.planner_params_path, "");
  EXPECT_EQ(dtm.site_dtm_file, fixtures + "maps/site_dtm.tif");
  EXPECT_EQ(dtm.site_material_file, "${POLIBOT_MAP_DIR}/site_materials.tif");

  const std::string bad = testing::TempDir() + "scenario_bad_planner_params.yaml";
  std::ofstream(bad) << "name: bad\nduration_s: 1\nstart: {}\nplanner_params: none.yaml\n"
                        "terrain: {type: flat}\n";
  try {
    sim::load_scenario(bad);
    FAIL() << "missing planner_params file accepted";
  } catch (const core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("parameter 'planner_params'"), std::string::npos)
        << e.what();
  }
}
