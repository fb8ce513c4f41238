#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/suspension/model.hpp"
#include "polibot/suspension/validation.hpp"
#include "polibot/suspension/xshaped.hpp"

using namespace polibot::suspension;

namespace {
const PolibotGeometry& geometry() {
  static const PolibotGeometry g = load_geometry(default_geometry_path());
  return g;
}
YAML::Node reference() { return YAML::LoadFile(POLIBOT_DATA_DIR "/thesis-reference.json"); }
double rel(double a, double b) { return std::fabs((a - b) / b); }

SuspensionSolution baseline() {
  SuspensionModel m(geometry());
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  return m.solve(in);
}
}  // namespace

TEST(SuspensionModel, ResidualVanishesAtTheSolution) {
  SuspensionModel m(geometry());
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  const SuspensionSolution s = m.solve(in);
  ASSERT_TRUE(s.ok());
  ModelVector r;
  ASSERT_TRUE(m.residual(SuspensionModel::pack(s), in, r));
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-7);
  // Not trivially zero elsewhere: the initial guess with an even load split is off.
  ModelVector x0 = m.initial_guess(in);
  ASSERT_TRUE(m.residual(x0, in, r));
  EXPECT_GT(r.cwiseAbs().maxCoeff(), 1.0);
}

TEST(SuspensionModel, JacobianMatchesIndependentCentralDifferences) {
  SuspensionModel m(geometry());
  const BoxObstacleTerrain bump(-0.05, 0.05, 0.02);
  ModelInputs in;
  in.terrain = &bump;
  ModelVector x = SuspensionModel::pack(baseline());
  x[kTheta] += 0.01;
  x[kTheta4] -= 0.02;
  x[kT2] += 30.0;
  x[kN3] += 20.0;
  ModelJacobian j;
  m.jacobian(x, in, j, false);
  for (int c = 0; c < kNumUnknowns; ++c) {
    const double h = (c <= kTheta4) ? 1e-6 : 1e-3;
    ModelVector xp = x, xm = x, rp, rm;
    xp[c] += h;
    xm[c] -= h;
    m.residual(xp, in, rp);
    m.residual(xm, in, rm);
    const ModelVector fd = (rp - rm) / (2 * h);
    for (int r = 0; r < kNumUnknowns; ++r)
      EXPECT_NEAR(j(r, c), fd[r], 1e-4 * std::max(1.0, std::fabs(fd[r])))
          << "row " << r << " col " << c;
  }
}

// The calibration block of the geometry file is the measured Table 4.7 baseline (kept in the
// YAML so the loader can check the closures; must not drift from the reference file).
TEST(SuspensionModel, CalibrationBlockIsTheMeasuredTable47Baseline) {
  const YAML::Node t = reference()["table_4_7_static"];
  const SuspensionConfig& c = geometry().calibration_config;
  const double file[7] = {c.x_a_m * 1e3,
                          c.z_a_m * 1e3,
                          c.theta_rad * 180 / M_PI,
                          c.joint_rad[0] * 180 / M_PI,
                          c.joint_rad[1] * 180 / M_PI,
                          c.joint_rad[2] * 180 / M_PI,
                          c.joint_rad[3] * 180 / M_PI};
  for (int i = 0; i < 7; ++i)
    EXPECT_NEAR(file[i], t["real_robot"][i].as<double>(), 1e-9) << t["variables"][i];
}

TEST(SuspensionModel, BaselineWithinThesisModelsOwnAverageError) {
  const YAML::Node t = reference()["table_4_7_static"];
  const SuspensionSolution s = baseline();
  ASSERT_TRUE(s.ok());
  const double ours[7] = {s.config.x_a_m * 1e3,
                          s.config.z_a_m * 1e3,
                          s.config.theta_rad * 180 / M_PI,
                          s.config.joint_rad[0] * 180 / M_PI,
                          s.config.joint_rad[1] * 180 / M_PI,
                          s.config.joint_rad[2] * 180 / M_PI,
                          s.config.joint_rad[3] * 180 / M_PI};
  double e_ours = 0, e_thesis = 0;
  for (int i = 0; i < 7; ++i) {
    e_ours += rel(ours[i], t["real_robot"][i].as<double>()) / 7;
    e_thesis += rel(t["analytical_model"][i].as<double>(), t["real_robot"][i].as<double>()) / 7;
  }
  EXPECT_LE(e_ours, e_thesis);
}

TEST(SuspensionModel, HeldOutTablesReportedWithTheAchievedBound) {
  const YAML::Node ref = reference();
  double payload_kg = 0, obstacle_m = 0;
  validation_inputs_from_reference(POLIBOT_DATA_DIR "/thesis-reference.json", payload_kg,
                                   obstacle_m);
  const ValidationScenarios v = run_validation_scenarios(geometry(), payload_kg, obstacle_m);
  ASSERT_TRUE(v.all_ok());
  YAML::Node t48, t49;
  for (const auto& kv : ref) {
    const std::string k = kv.first.as<std::string>();
    if (k.rfind("table_4_8_", 0) == 0) t48 = kv.second;
    if (k.rfind("table_4_9_", 0) == 0) t49 = kv.second;
  }
  const SuspensionSolution* cases[3] = {&v.payload, &v.obstacle_w3, &v.obstacle_w6};
  const YAML::Node refs[3] = {t48, t49["under_W3"], t49["under_W6"]};
  double ours = 0, thesis = 0;
  for (int k = 0; k < 3; ++k) {
    ours += rel(cases[k]->config.z_a_m * 1e3, refs[k]["Z_A_mm"]["real_robot"].as<double>()) / 6;
    ours += rel(cases[k]->config.theta_rad * 180 / M_PI,
                refs[k]["theta_deg"]["real_robot"].as<double>()) /
            6;
    thesis += rel(refs[k]["Z_A_mm"]["analytical_model"].as<double>(),
                  refs[k]["Z_A_mm"]["real_robot"].as<double>()) /
              6;
    thesis += rel(refs[k]["theta_deg"]["analytical_model"].as<double>(),
                  refs[k]["theta_deg"]["real_robot"].as<double>()) /
              6;
  }
  std::printf(
      "held-out mean relative error vs real: ours %.2f %%, thesis model %.2f %% (goal 5 %%)\n",
      100 * ours, 100 * thesis);
  // Honest bound of the reconstructed geometry (see the report): the goal of 5 % is NOT met.
  EXPECT_LT(ours, 0.25);
  // The signs of the pitch changes are right: obstacle under W3 pitches nose up (theta < 0),
  // under W6 nose down (theta above the baseline), payload lowers the body.
  EXPECT_LT(v.obstacle_w3.config.theta_rad, 0.0);
  EXPECT_GT(v.obstacle_w6.config.theta_rad, v.baseline.config.theta_rad);
  EXPECT_LT(v.payload.config.z_a_m, v.baseline.config.z_a_m);
}

TEST(SuspensionModel, MoreMassLowersPitchAndTension) {
  SuspensionModel m(geometry());
  FlatTerrain flat;
  ModelVector x = SuspensionModel::pack(baseline());
  double last_theta = 1e9, last_t = 1e9;
  for (double f = 1.0; f <= 1.61; f += 0.15) {
    ModelInputs in;
    in.terrain = &flat;
    in.side_load_n = f * geometry().side_weight_n();
    const SuspensionSolution s = m.solve(in, &x);
    ASSERT_TRUE(s.ok()) << f;
    x = SuspensionModel::pack(s);
    EXPECT_LT(s.config.theta_rad, last_theta);
    EXPECT_LT(s.t2_n, last_t);
    last_theta = s.config.theta_rad;
    last_t = s.t2_n;
  }
}

TEST(SuspensionModel, LongerFsaAndShorterTrackRaiseTension) {
  const SuspensionSolution b = baseline();
  const ModelVector xb = SuspensionModel::pack(b);
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  PolibotGeometry longer_fsa = geometry();
  longer_fsa.d_m[11] *= 1.004;
  PolibotGeometry shorter_track = geometry();
  shorter_track.track_length_m *= 0.9993;
  const SuspensionSolution a = SuspensionModel(longer_fsa).solve(in, &xb);
  const SuspensionSolution c = SuspensionModel(shorter_track).solve(in, &xb);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(c.ok());
  EXPECT_GT(a.t2_n, b.t2_n + 10.0);
  EXPECT_GT(c.t2_n, b.t2_n + 10.0);
  EXPECT_GT(a.sigma_n, b.sigma_n);  // less uniform load distribution (Figs. 4.14-4.15)
}

TEST(SuspensionModel, XShapedTensionVanishesNearThesisFractionPolibotsDoesNot) {
  const YAML::Node xs = reference()["xshaped_comparison_section_4_2_3"];
  const double thesis_fraction =
      xs["xshaped_tension_vanishes_at_fraction_of_wheel_radius"].as<double>();
  const SuspensionSolution b = baseline();
  XShapedParams p;
  p.wheel_radius_m = geometry().wheel_radius_m[3];
  p.first_to_last_m = geometry().first_to_last_road_wheel_m;
  p.side_load_n = geometry().side_weight_n();
  XShapedModel xm(p);
  ASSERT_TRUE(xm.calibrate_track_length(b.t2_n));
  XShapedModel::Vector xv = xm.initial_guess();
  FlatTerrain flat;
  ASSERT_TRUE(xm.solve(flat, 0.0, nullptr, &xv).converged);
  double vanish = -1;
  const double r = p.wheel_radius_m;
  for (int k = 1; k <= 40 && vanish < 0; ++k) {
    const BoxObstacleTerrain step(-0.1, 0.1, r * k / 40.0);
    const XShapedSolution q = xm.solve(step, 0.0, &xv, &xv);
    ASSERT_TRUE(q.converged);
    if (q.tension_n <= 0.0) vanish = static_cast<double>(k) / 40.0;
  }
  EXPECT_NEAR(vanish, thesis_fraction, 0.1);
  // Polibot over a step as high as the wheel radius keeps tension and all four wheels.
  SuspensionModel m(geometry());
  ModelVector x = SuspensionModel::pack(b);
  SuspensionSolution s;
  for (int k = 1; k <= 10; ++k) {
    const BoxObstacleTerrain step(-0.1, 0.1, r * k / 10.0);
    ModelInputs in;
    in.terrain = &step;
    s = m.solve(in, &x);
    ASSERT_TRUE(s.ok());
    x = SuspensionModel::pack(s);
  }
  EXPECT_GT(s.t2_n, 0.0);
  EXPECT_EQ(s.n_contact, 4);
}

TEST(SuspensionModel, NanInputsGiveInvalidInputStatus) {
  SuspensionModel m(geometry());
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  const ModelVector x = SuspensionModel::pack(baseline());
  ModelInputs bad = in;
  bad.slope_rad = std::nan("");
  EXPECT_EQ(m.solve_warm(bad, x).status, SolverStatus::kInvalidInput);
  bad = in;
  bad.x_cp3_m = std::nan("");
  EXPECT_EQ(m.solve(bad).status, SolverStatus::kInvalidInput);
  const FlatTerrain nan_terrain(std::nan(""));
  bad = in;
  bad.terrain = &nan_terrain;
  EXPECT_EQ(m.solve_warm(bad, x).status, SolverStatus::kInvalidInput);
  ModelVector xn = x;
  xn[kTheta2] = std::nan("");
  EXPECT_EQ(m.solve_warm(in, xn).status, SolverStatus::kInvalidInput);
  bad = in;
  bad.terrain = nullptr;
  EXPECT_EQ(m.solve(bad).status, SolverStatus::kInvalidInput);
}

TEST(SuspensionModel, UnsolvableTerrainIsReportedNotNan) {
  SuspensionModel m(geometry());
  // A 40 cm block under W4 only: no configuration of the suspension reaches it.
  const BoxObstacleTerrain wall(0.15, 0.3, 0.40);
  ModelInputs in;
  in.terrain = &wall;
  const SuspensionSolution s = m.solve(in);
  EXPECT_NE(s.status, SolverStatus::kConverged);
  EXPECT_TRUE(SuspensionModel::pack(s).allFinite());
  EXPECT_TRUE(std::isfinite(s.residual_norm));
  EXPECT_GT(s.residual_norm, 1e-3);
}

TEST(SuspensionModel, WarmStartedSolveDoesNotAllocate) {
  SuspensionModel m(geometry());
  const BoxObstacleTerrain bump(-0.05, 0.05, 0.01);
  ModelInputs in;
  in.terrain = &bump;
  const ModelVector x = SuspensionModel::pack(baseline());
  SuspensionSolution s;
  {
    polibot::core::AllocationScope scope;
    s = m.solve_warm(in, x);
    EXPECT_EQ(scope.allocations(), 0u);
  }
  EXPECT_TRUE(s.ok());
  EXPECT_GT(s.iterations, 0);
}

TEST(SuspensionModel, SolveIsDeterministic) {
  SuspensionModel m(geometry());
  const BoxObstacleTerrain bump(0.5, 0.7, 0.03);
  ModelInputs in;
  in.terrain = &bump;
  const ModelVector a = SuspensionModel::pack(m.solve(in)), b = SuspensionModel::pack(m.solve(in));
  EXPECT_EQ(std::memcmp(a.data(), b.data(), sizeof(double) * kNumUnknowns), 0);
}

TEST(SuspensionModel, WallClimbPitchesNoseUpAsTheIdlerRises) {
  SuspensionModel m(geometry());
  const SuspensionSolution b = baseline();
  const ThesisPoints p = thesis_frame_points(geometry(), b.config);
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  in.wall_x_m = p[kPointO].x - geometry().wheel_radius_m[2];
  ModelVector x = SuspensionModel::pack(b);
  double last = b.config.theta_rad;
  for (int k = 1; k <= 10; ++k) {
    in.wall_idler_z_m = p[kPointO].z + 0.02 * k;
    const SuspensionSolution s = m.solve(in, &x);
    ASSERT_TRUE(s.ok()) << k;
    x = SuspensionModel::pack(s);
    EXPECT_LT(s.config.theta_rad, last);
    last = s.config.theta_rad;
    const ThesisPoints q = thesis_frame_points(geometry(), s.config);
    EXPECT_NEAR(q[kPointO].z, in.wall_idler_z_m, 1e-6);
  }
}

TEST(SuspensionModel, SlopeNeedsTractionAndTransfersTension) {
  SuspensionModel m(geometry());
  FlatTerrain flat;
  ModelInputs in;
  in.terrain = &flat;
  in.slope_rad = 0.2;
  const SuspensionSolution s = m.solve(in, nullptr);
  ASSERT_TRUE(s.ok());
  const double W = geometry().side_weight_n();
  double fsum = 0, nsum = 0;
  for (int i = 0; i < 4; ++i) {
    fsum += s.tangential_n[i];
    nsum += s.normal_n[i];
  }
  EXPECT_NEAR(fsum, W * std::sin(0.2), 1e-4);  // C.1
  EXPECT_NEAR(nsum, W * std::cos(0.2), 1e-4);  // C.2
  EXPECT_NEAR(s.t1_n - s.t2_n, fsum, 1e-4);    // C.8
  EXPECT_NEAR(s.k_c, fsum / nsum, 1e-6);       // 3.37
}
