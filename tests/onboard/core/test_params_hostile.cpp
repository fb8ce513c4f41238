// Issue 16: a key given twice in a YAML parameter file is an error naming the key (yaml-cpp keeps
// both and the lookup silently took the first).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "polibot/core/params.hpp"

using polibot::core::ParamError;
using polibot::core::ParamReader;

TEST(ParamsHostile, DuplicateKeyIsAnErrorNamingIt) {
  try {
    ParamReader::from_string("a: 1\nb: 2\na: 3\n", "dup.yaml");
    FAIL() << "duplicate key accepted";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("'a'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("twice"), std::string::npos) << e.what();
  }
}

TEST(ParamsHostile, NestedDuplicateKeyNamesTheFullKey) {
  try {
    ParamReader::from_string("drive:\n  max_speed_m_s: 1\n  max_speed_m_s: 2\n", "dup.yaml");
    FAIL() << "duplicate key accepted";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("drive.max_speed_m_s"), std::string::npos) << e.what();
  }
}

// Issue 16: a path key whose file is missing is reported by file and key, not by the path alone.
TEST(ParamsHostile, PathKeyNamingAMissingFileNamesTheKey) {
  const std::string dir =
      (std::filesystem::path(testing::TempDir()) / "params_path_key").lexically_normal().string();
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/here.tif") << "x";
  ParamReader r = ParamReader::from_string(
      "map:\n  dtm: " + dir + "/here.tif\n  materials: " + dir + "/gone.tif\n", "planner.yaml");
  ParamReader m = r.child("map");
  EXPECT_EQ(m.get_existing_path("dtm"), dir + "/here.tif");
  try {
    m.get_existing_path("materials");
    FAIL() << "missing file accepted";
  } catch (const ParamError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("planner.yaml: parameter 'map.materials'"), std::string::npos) << w;
    EXPECT_NE(w.find(dir + "/gone.tif' does not exist"), std::string::npos) << w;
  }
  try {
    ParamReader::from_string("map: {}\n", "planner.yaml").child("map").get_existing_path("dtm");
    FAIL() << "missing key accepted";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("'map.dtm': missing"), std::string::npos) << e.what();
  }
}

// Overlays (`base:`): a base that is no regular file (a folder, a device that never ends), an
// empty or null base and a base that names the overlay itself are errors, never a hang.
TEST(ParamsHostile, BaseThatIsNotARegularFileIsAnError) {
  const std::filesystem::path dir =
      std::filesystem::path(testing::TempDir()) / "params_hostile_base";
  std::filesystem::create_directories(dir / "folder.yaml");
  const std::vector<std::string> bases = {"folder.yaml", "/dev/zero", "/dev/null",   "''",
                                          "~",           "{a: 1}",    "overlay.yaml"};
  for (const std::string& b : bases) {
    std::ofstream(dir / "overlay.yaml") << "base: " << b << "\nx: 1\n";
    try {
      ParamReader::from_file((dir / "overlay.yaml").string());
      FAIL() << "base " << b << " accepted";
    } catch (const ParamError& e) {
      EXPECT_NE(std::string(e.what()).find((dir / "overlay.yaml").string()), std::string::npos)
          << e.what();
    }
  }
}
