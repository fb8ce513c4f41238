// The stack's world description (params/world.yaml) and the run-time resource lookup
// (resources.hpp): one source of truth per quantity, no compiled-in source paths.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "polibot/core/params.hpp"
#include "polibot/core/resources.hpp"
#include "polibot/core/world.hpp"

namespace fs = std::filesystem;
using polibot::core::World;

namespace {
const std::string kWorld = POLIBOT_SOURCE_DIR "/params/world.yaml";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// A scratch folder with a copy of the shipped world file, edited by `edit`.
std::string scratch_world(const std::string& tag, const std::function<void(YAML::Node&)>& edit) {
  const fs::path dir = fs::path(testing::TempDir()) / ("polibot_world_" + tag);
  fs::create_directories(dir);
  YAML::Node n = YAML::LoadFile(kWorld);
  n["geometry_file"] = POLIBOT_SOURCE_DIR "/onboard/suspension/params/polibot_geometry.yaml";
  edit(n);
  const fs::path p = dir / "world.yaml";
  std::ofstream(p) << n;
  return p.string();
}
}  // namespace

TEST(World, ShippedFileLoadsAndResolvesTheGeometryBesideItsConfigFolder) {
  // The shipped world names its geometry relative to itself; the source folder params/ has no
  // geometry file, so it is found in the config folder of this build (build/etc/polibot).
  const World w = polibot::core::load_world(polibot::core::find_config("world.yaml"));
  EXPECT_TRUE(fs::exists(w.geometry_file)) << w.geometry_file;
  EXPECT_GT(w.gravity_m_s2, 0.0);
  EXPECT_TRUE(w.soils[polibot::core::kWorldPaved].rigid);
  EXPECT_FALSE(w.soils[polibot::core::kWorldSand].rigid);
}

// The vehicle numbers and the regolith are the thesis's stated inputs: checked against the
// transcription in data/thesis-reference.json, so a typo in world.yaml fails here.
TEST(World, VehicleAndRegolithAgreeWithTheThesisReference) {
  const World w = polibot::core::load_world(polibot::core::default_world_path());
  const YAML::Node j = YAML::LoadFile(POLIBOT_DATA_DIR "/thesis-reference.json");
  const YAML::Node p = j["polibot"];
  EXPECT_DOUBLE_EQ(w.vehicle.mass_kg,
                   p["mass_kg"]["measured_and_multibody_section_4_2_4_1"].as<double>());
  EXPECT_NEAR(w.vehicle.cog_height_m,
              (-p["cog_vehicle_coords_mm_table_4_6"]["Z"].as<double>() +
               p["road_wheel_W3_radius_mm"].as<double>()) /
                  1000.0,
              1e-12);
  EXPECT_NEAR(w.vehicle.track_gauge_m, p["track_gauge_mm_derived"]["value"].as<double>() / 1000.0,
              1e-12);
  EXPECT_NEAR(w.vehicle.track_width_m, p["track"]["width_mm"].as<double>() / 1000.0, 1e-12);
  EXPECT_NEAR(w.vehicle.contact_length_m,
              p["first_to_last_road_wheel_mm_section_4_2_3"].as<double>() / 1000.0, 1e-12);
  EXPECT_NEAR(w.vehicle.sprocket_radius_m, p["sprocket"]["diameter_mm"].as<double>() / 2000.0,
              1e-12);
  EXPECT_DOUBLE_EQ(w.vehicle.gearbox_ratio, p["motors"]["gearbox_ratio_tau"].as<double>());
  const YAML::Node r = j["planning"]["regolith_bekker"];
  const auto& sand = w.soils[polibot::core::kWorldSand];
  EXPECT_DOUBLE_EQ(sand.n, r["n"].as<double>());
  EXPECT_DOUBLE_EQ(sand.k_c, r["k_c"].as<double>());
  EXPECT_DOUBLE_EQ(sand.k_phi, r["k_phi"].as<double>());
}

TEST(World, OutOfRangeGravityIsNamed) {
  const std::string f = scratch_world("gravity", [](YAML::Node& n) { n["gravity_m_s2"] = 1000.0; });
  const std::string msg = error_of([&] { polibot::core::load_world(f); });
  EXPECT_NE(msg.find("gravity_m_s2"), std::string::npos) << msg;
}

TEST(World, UnknownSoilKeyIsNamed) {
  const std::string f =
      scratch_world("soil", [](YAML::Node& n) { n["soils"]["sand"]["kphi"] = 1.0; });
  const std::string msg = error_of([&] { polibot::core::load_world(f); });
  EXPECT_NE(msg.find("kphi"), std::string::npos) << msg;
}

TEST(World, MissingGeometryFileSaysWhereItLooked) {
  const std::string f =
      scratch_world("geometry", [](YAML::Node& n) { n["geometry_file"] = "nowhere.yaml"; });
  const std::string msg = error_of([&] { polibot::core::load_world(f); });
  EXPECT_NE(msg.find("nowhere.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("looked in"), std::string::npos) << msg;
  // Issue 16: the error names the file and the key, not only the path it holds.
  EXPECT_NE(msg.find(f + ": parameter 'geometry_file'"), std::string::npos) << msg;
}

TEST(Resources, ConfigAndShareFoldersAreFoundBesideTheExecutable) {
  // Test binaries live in build/tests: ../etc/polibot and ../share/polibot are the build tree's
  // staged folders, found from the executable's location alone.
  const fs::path exe = polibot::core::executable_dir();
  EXPECT_EQ(fs::path(polibot::core::config_dir()),
            (exe / ".." / "etc" / "polibot").lexically_normal());
  EXPECT_EQ(fs::path(polibot::core::share_dir()),
            (exe / ".." / "share" / "polibot").lexically_normal());
  EXPECT_TRUE(fs::exists(polibot::core::find_share("data/thesis-reference.json")));
  EXPECT_TRUE(fs::exists(polibot::core::find_config("planner.yaml")));
}

TEST(Resources, EnvironmentOverridesTheFolders) {
  const fs::path dir = fs::path(testing::TempDir()) / "polibot_conf_override";
  fs::create_directories(dir);
  std::ofstream(dir / "planner.yaml") << "x: 1\n";
  setenv("POLIBOT_CONFIG_DIR", dir.c_str(), 1);
  const std::string found = polibot::core::find_config("planner.yaml");
  const std::string missing = error_of([] { polibot::core::find_config("absent.yaml"); });
  unsetenv("POLIBOT_CONFIG_DIR");
  EXPECT_EQ(fs::path(found), dir / "planner.yaml");
  EXPECT_NE(missing.find("absent.yaml"), std::string::npos) << missing;
  EXPECT_NE(missing.find("POLIBOT_CONFIG_DIR"), std::string::npos) << missing;
}

TEST(Resources, RelativeResourceIsFoundBesideTheFileThenInTheShareFolder) {
  const fs::path dir = fs::path(testing::TempDir()) / "polibot_resource_beside";
  fs::create_directories(dir / "models");
  std::ofstream(dir / "models" / "m.bin") << "m";
  EXPECT_EQ(fs::path(polibot::core::resolve_resource("models/m.bin", dir.string(), "model_file")),
            dir / "models" / "m.bin");
  // Not beside the file: the share folder's copy.
  EXPECT_EQ(
      fs::path(polibot::core::resolve_resource("data/thesis-reference.json", dir.string(), "k")),
      fs::path(polibot::core::find_share("data/thesis-reference.json")));
  const std::string msg = error_of(
      [&] { polibot::core::resolve_resource("models/none.bin", dir.string(), "model_file"); });
  EXPECT_NE(msg.find("model_file"), std::string::npos) << msg;
  EXPECT_NE(msg.find(dir.string()), std::string::npos) << msg;
}
