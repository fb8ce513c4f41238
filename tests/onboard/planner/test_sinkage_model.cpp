// The planner's cost-c4 sinkage: the suspension-model service of polibot_sinkage driven by the
// stack's world description (params/world.yaml: soil table, gravity, geometry), not by constants.
#include <gtest/gtest.h>

#include <array>
#include <memory>

#include "polibot/planner/sinkage_model.hpp"

namespace pp = polibot::planner;

namespace {
const polibot::core::World& world() {
  static const polibot::core::World w =
      polibot::core::load_world(polibot::core::default_world_path());
  return w;
}
std::array<pp::BekkerParams, 3> soils() { return pp::soil_table_from_world(world()); }
std::unique_ptr<pp::SinkageModel> model(const std::array<pp::BekkerParams, 3>& soils, double g) {
  return pp::make_suspension_sinkage_model(soils, g, world().geometry_file);
}
}  // namespace

TEST(PlannerSinkage, RigidMaterialDoesNotSinkAndSoftSinksMore) {
  const auto s = model(soils(), 3.721);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->sinkage_m(0.0, 0.0, 0), 0.0);
  const double gravel = s->sinkage_m(0.0, 0.0, 1), sand = s->sinkage_m(0.0, 0.0, 2);
  EXPECT_GT(gravel, 0.0);
  EXPECT_GT(sand, gravel);
}

TEST(PlannerSinkage, UnknownMaterialCountsAsSand) {
  const auto s = model(soils(), 3.721);
  EXPECT_EQ(s->sinkage_m(0.1, 0.0, -1), s->sinkage_m(0.1, 0.0, 2));
  EXPECT_EQ(s->sinkage_m(0.1, 0.0, 7), s->sinkage_m(0.1, 0.0, 2));
}

TEST(PlannerSinkage, ConfiguredSoilChangesTheResult) {
  auto stiff = soils();
  stiff[1].k_phi *= 4.0;
  const auto a = model(soils(), 3.721);
  const auto b = model(stiff, 3.721);
  // n = 1: z is inversely proportional to k_c / b + k_phi (k_c / b is small next to k_phi).
  EXPECT_NEAR(b->sinkage_m(0.0, 0.0, 1) / a->sinkage_m(0.0, 0.0, 1), 0.25, 0.01);
}

TEST(PlannerSinkage, MarsGravitySinksLessThanEarth) {
  const auto mars = model(soils(), 3.721);
  const auto earth = model(soils(), 9.81);
  EXPECT_LT(mars->sinkage_m(0.0, 0.0, 2), 0.6 * earth->sinkage_m(0.0, 0.0, 2));
}

// Cross-check against the rigid-track reference (uniform pressure over the road-wheel span): the
// sinusoidal lobes under the wheels (Fig. 3.26) peak above the mean pressure, by about pi/2 for
// even wheel loads, so the model's sinkage is larger but of the same order.
TEST(PlannerSinkage, WheelLobesSinkDeeperThanTheRigidTrackReference) {
  pp::VehicleParams v = pp::vehicle_params_from_world(world());
  v.gravity_m_s2 = 3.721;
  const pp::BekkerSinkageModel rigid_track(v, soils());
  const auto lobes = model(soils(), 3.721);
  for (double slope : {0.0, 0.1, 0.2}) {
    const double ratio = lobes->sinkage_m(0.0, slope, 2) / rigid_track.sinkage_m(0.0, slope, 2);
    EXPECT_GT(ratio, 1.2) << "lateral slope " << slope;
    EXPECT_LT(ratio, 4.0) << "lateral slope " << slope;
  }
}
