#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/suspension/sinkage.hpp"

using namespace polibot::suspension;

namespace {
const PolibotGeometry& geometry() {
  static const PolibotGeometry g = load_geometry(default_geometry_path());
  return g;
}
const SinkageService& service() {
  static const SinkageService s(geometry());
  return s;
}
// The regolith of thesis section 4.3, read from the reference file (not retyped).
BekkerParams regolith() {
  const YAML::Node r = YAML::LoadFile(POLIBOT_DATA_DIR
                                      "/thesis-reference.json")["planning"]["regolith_bekker"];
  return {r["n"].as<double>(), r["k_c"].as<double>(), r["k_phi"].as<double>()};
}
}  // namespace

TEST(Sinkage, FlatGroundMatchesBekkerOnTheSinusoidalPeak) {
  TrackSinkage t;
  const BekkerParams b = regolith();
  ASSERT_TRUE(service().sinkage(0.0, 0.0, b, t));
  EXPECT_NEAR(t.load_n[0], t.load_n[1], 1e-9);
  EXPECT_NEAR(t.load_n[0], 0.5 * geometry().mass_kg * geometry().gravity_m_s2, 1e-6);
  // Wheel loads of the table carry the track load (Eq. C.2).
  EXPECT_NEAR(t.wheel_n[0][0] + t.wheel_n[0][1] + t.wheel_n[0][2] + t.wheel_n[0][3], t.load_n[0],
              1e-3 * t.load_n[0]);
  // Eq. 3.76 with n = 1: z = p / (k_c / b + k_phi).
  const double modulus = 1e3 * (b.k_c / geometry().track_width_m + b.k_phi);
  EXPECT_NEAR(t.sinkage_m[0], t.peak_pressure_pa[0] / modulus, 1e-12);
  EXPECT_GT(t.sinkage_m[0], 1e-3);  // millimetres on regolith at ~kPa
  EXPECT_LT(t.sinkage_m[0], 5e-2);
  EXPECT_DOUBLE_EQ(service().sinkage_m(0.0, 0.0, b), std::max(t.sinkage_m[0], t.sinkage_m[1]));
}

TEST(Sinkage, LateralSlopeLoadsOneTrackAndSinksDeeper) {
  const BekkerParams b = regolith();
  TrackSinkage flat, tilted;
  ASSERT_TRUE(service().sinkage(0.0, 0.0, b, flat));
  ASSERT_TRUE(service().sinkage(0.0, 0.2, b, tilted));
  EXPECT_GT(tilted.load_n[0], tilted.load_n[1]);  // gamma > 0 loads the left track (Eq. 3.75)
  EXPECT_GT(service().sinkage_m(0.0, 0.2, b), service().sinkage_m(0.0, 0.0, b));
  EXPECT_NEAR(service().sinkage_m(0.0, 0.2, b), service().sinkage_m(0.0, -0.2, b), 1e-12);
}

TEST(Sinkage, LongitudinalSlopeShiftsLoadBetweenWheels) {
  const auto level = service().wheel_loads(geometry().side_weight_n(), 0.0);
  const auto up = service().wheel_loads(geometry().side_weight_n(), 0.3);
  double diff = 0;
  for (int i = 0; i < 4; ++i) diff += std::fabs(up[i] - level[i]);
  EXPECT_GT(diff, 5.0);
}

TEST(Sinkage, StifferSoilSinksLess) {
  const double rock = service().sinkage_m(0.0, 0.0, BekkerParams{1.0, 0.0, 1.0e6});
  const double gravel = service().sinkage_m(0.0, 0.0, BekkerParams{1.0, 10.0, 1.0e4});
  const double sand = service().sinkage_m(0.0, 0.0, regolith());
  EXPECT_GT(rock, 0.0);
  EXPECT_LT(rock, 1e-4);
  EXPECT_LT(rock, gravel);
  EXPECT_LT(gravel, sand);
}

TEST(Sinkage, ConfiguredGravityScalesTrackLoadsAndSinkage) {
  SinkageOptions mars;
  mars.gravity_m_s2 = 3.721;
  const SinkageService on_mars(geometry(), mars);
  TrackSinkage earth_t, mars_t;
  ASSERT_TRUE(service().sinkage(0.0, 0.0, regolith(), earth_t));
  ASSERT_TRUE(on_mars.sinkage(0.0, 0.0, regolith(), mars_t));
  EXPECT_NEAR(mars_t.load_n[0], 0.5 * geometry().mass_kg * 3.721, 1e-6);
  const auto& n = mars_t.wheel_n[0];
  EXPECT_NEAR(n[0] + n[1] + n[2] + n[3], mars_t.load_n[0], 1e-3 * mars_t.load_n[0]);
  // n = 1: sinkage follows the peak pressure, which falls with the load.
  EXPECT_LT(mars_t.sinkage_m[0], 0.6 * earth_t.sinkage_m[0]);
  EXPECT_GT(mars_t.sinkage_m[0], 0.2 * earth_t.sinkage_m[0]);
}

TEST(Sinkage, InvalidGravityThrowsAtConstruction) {
  SinkageOptions bad;
  bad.gravity_m_s2 = std::nan("");
  EXPECT_THROW(SinkageService(geometry(), bad), std::runtime_error);
  bad.gravity_m_s2 = 1e3;
  EXPECT_THROW(SinkageService(geometry(), bad), std::runtime_error);
}

TEST(Sinkage, BadInputReturnsMinusOne) {
  const BekkerParams sand = regolith();
  EXPECT_EQ(service().sinkage_m(std::nan(""), 0.0, sand), -1.0);
  EXPECT_EQ(service().sinkage_m(0.0, 2.0, sand), -1.0);
  EXPECT_EQ(service().sinkage_m(0.0, 0.0, BekkerParams{0.0, 1.0, 1.0}), -1.0);
  EXPECT_EQ(service().sinkage_m(0.0, 0.0, BekkerParams{1.0, -1.0, 1.0}), -1.0);
  EXPECT_EQ(service().sinkage_m(0.0, 0.0, BekkerParams{1.0, 0.0, 0.0}), -1.0);
  EXPECT_EQ(service().sinkage_m(0.0, 0.0, BekkerParams{1.0, 1.0, std::nan("")}), -1.0);
}

TEST(Sinkage, QueryDoesNotAllocate) {
  const BekkerParams b{1.1, 0.99, 1528.43};
  double acc = 0;
  polibot::core::AllocationScope scope;
  for (int i = 0; i < 100; ++i) acc += service().sinkage_m(0.001 * i, -0.002 * i, b);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(acc, 0.0);
}
