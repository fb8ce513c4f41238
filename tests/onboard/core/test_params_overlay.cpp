// Parameter overlays (`base: FILE`, params.hpp): deep merge, list replacement, base lookup beside
// the overlay and in the config folder, errors for a missing base and a cycle, unknown keys still
// rejected, paths relative to the file that gave them.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "param_error_of.hpp"
#include "polibot/core/params.hpp"

namespace fs = std::filesystem;
using polibot::core::ParamError;
using polibot::core::ParamReader;

namespace {

// A fresh folder per test (tests of one binary may run in any order).
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("params_overlay_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

const char* kBase =
    "drive:\n"
    "  max_speed_m_s: 0.4\n"
    "  goal_tolerance_m: 1.0\n"
    "  limits: {accel: 0.3, decel: 0.5}\n"
    "replan:\n"
    "  terrain_feedback: true\n"
    "  period_s: 2.0\n"
    "goal_m: [1.0, 2.0]\n"
    "name: base\n";
}  // namespace

TEST(ParamsOverlay, NestedMappingsMergeKeyByKey) {
  const fs::path d = fresh_dir("merge");
  write(d / "base.yaml", kBase);
  write(d / "site.yaml",
        "base: base.yaml\nreplan: {terrain_feedback: false}\ndrive:\n  limits: {decel: 0.9}\n"
        "extra: 3\n");
  ParamReader r = ParamReader::from_file((d / "site.yaml").string());
  ParamReader drive = r.child("drive");
  EXPECT_DOUBLE_EQ(drive.get_double("max_speed_m_s", 0, 10), 0.4);  // base's
  EXPECT_DOUBLE_EQ(drive.get_double("goal_tolerance_m", 0, 10), 1.0);
  ParamReader lim = drive.child("limits");
  EXPECT_DOUBLE_EQ(lim.get_double("accel", 0, 10), 0.3);  // base's, beside an overlaid key
  EXPECT_DOUBLE_EQ(lim.get_double("decel", 0, 10), 0.9);  // overlay's
  ParamReader replan = r.child("replan");
  EXPECT_FALSE(replan.get_bool("terrain_feedback"));
  EXPECT_DOUBLE_EQ(replan.get_double("period_s", 0, 10), 2.0);
  EXPECT_EQ(r.get_string("name"), "base");
  EXPECT_EQ(r.get_int("extra", 0, 10), 3);  // a key only the overlay has
  r.get_double_list("goal_m", -10, 10, 2);
  lim.finish();
  drive.finish();
  replan.finish();
  EXPECT_NO_THROW(r.finish());  // `base` itself is consumed
  EXPECT_EQ(r.source(), (d / "site.yaml").string());
}

TEST(ParamsOverlay, ListsAndScalarsReplaceWhole) {
  const fs::path d = fresh_dir("lists");
  write(d / "base.yaml", "goal_m: [1.0, 2.0, 3.0]\nreplan: {period_s: 2.0}\nname: base\n");
  // A list replaces the base's list (never appended); a scalar replaces even a mapping.
  write(d / "site.yaml", "base: base.yaml\ngoal_m: [9.0]\nreplan: off\n");
  ParamReader r = ParamReader::from_file((d / "site.yaml").string());
  EXPECT_EQ(r.get_double_list("goal_m", -10, 10), std::vector<double>{9.0});
  EXPECT_EQ(r.get_string("replan"), "off");
  EXPECT_EQ(r.get_string("name"), "base");
  EXPECT_NO_THROW(r.finish());
}

TEST(ParamsOverlay, ChainsOfBasesMergeInOrder) {
  const fs::path d = fresh_dir("chain");
  write(d / "a.yaml", "x: 1\ny: 1\nz: 1\n");
  write(d / "sub/b.yaml", "base: ../a.yaml\ny: 2\nz: 2\n");
  write(d / "c.yaml", "base: sub/b.yaml\nz: 3\n");
  ParamReader r = ParamReader::from_file((d / "c.yaml").string());
  EXPECT_EQ(r.get_int("x", 0, 9), 1);
  EXPECT_EQ(r.get_int("y", 0, 9), 2);
  EXPECT_EQ(r.get_int("z", 0, 9), 3);
  EXPECT_NO_THROW(r.finish());
}

TEST(ParamsOverlay, BaseIsFoundInTheConfigFolder) {
  const fs::path d = fresh_dir("config");
  write(d / "etc/planner_cfg.yaml", kBase);
  write(d / "site/site.yaml", "base: planner_cfg.yaml\nname: site\n");
  const char* old = getenv("POLIBOT_CONFIG_DIR");
  const std::string saved = old ? old : "";
  setenv("POLIBOT_CONFIG_DIR", (d / "etc").c_str(), 1);
  std::string name, err;
  try {
    ParamReader r = ParamReader::from_file((d / "site/site.yaml").string());
    name = r.get_string("name");
    EXPECT_TRUE(r.child("replan").get_bool("terrain_feedback"));
  } catch (const ParamError& e) {
    err = e.what();
  }
  if (old)
    setenv("POLIBOT_CONFIG_DIR", saved.c_str(), 1);
  else
    unsetenv("POLIBOT_CONFIG_DIR");
  EXPECT_EQ(err, "");
  EXPECT_EQ(name, "site");
}

TEST(ParamsOverlay, BesideTheOverlayWinsOverTheConfigFolder) {
  const fs::path d = fresh_dir("beside");
  write(d / "etc/p.yaml", "name: config\n");
  write(d / "site/p.yaml", "name: beside\n");
  write(d / "site/site.yaml", "base: p.yaml\n");
  setenv("POLIBOT_CONFIG_DIR", (d / "etc").c_str(), 1);
  const std::string name =
      ParamReader::from_file((d / "site/site.yaml").string()).get_string("name");
  unsetenv("POLIBOT_CONFIG_DIR");
  EXPECT_EQ(name, "beside");
}

TEST(ParamsOverlay, MissingBaseNamesOverlayAndBase) {
  const fs::path d = fresh_dir("missing");
  write(d / "site.yaml", "base: nowhere_planner.yaml\nname: x\n");
  const std::string msg = error_of([&] { ParamReader::from_file((d / "site.yaml").string()); });
  EXPECT_NE(msg.find((d / "site.yaml").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("base 'nowhere_planner.yaml' not found"), std::string::npos) << msg;
  EXPECT_NE(msg.find((d / "nowhere_planner.yaml").string()), std::string::npos) << msg;
}

TEST(ParamsOverlay, BaseThatIsNotAMappingNamesBoth) {
  const fs::path d = fresh_dir("notmap");
  write(d / "list.yaml", "- 1\n- 2\n");
  write(d / "site.yaml", "base: list.yaml\n");
  const std::string msg = error_of([&] { ParamReader::from_file((d / "site.yaml").string()); });
  EXPECT_NE(msg.find((d / "site.yaml").string() + ": base 'list.yaml'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("top level must be a mapping"), std::string::npos) << msg;
  write(d / "bad.yaml", "base: [a, b]\n");
  const std::string msg2 = error_of([&] { ParamReader::from_file((d / "bad.yaml").string()); });
  EXPECT_NE(msg2.find("parameter 'base': expected a parameter file name"), std::string::npos)
      << msg2;
}

TEST(ParamsOverlay, CycleIsAnErrorNamingTheChain) {
  const fs::path d = fresh_dir("cycle");
  write(d / "a.yaml", "base: b.yaml\nx: 1\n");
  write(d / "b.yaml", "base: a.yaml\ny: 1\n");
  const std::string a = (d / "a.yaml").string(), b = (d / "b.yaml").string();
  const std::string msg = error_of([&] { ParamReader::from_file(a); });
  EXPECT_NE(msg.find("cycle"), std::string::npos) << msg;
  EXPECT_NE(msg.find(a + " -> " + b + " -> " + a), std::string::npos) << msg;
  write(d / "self.yaml", "base: self.yaml\n");
  EXPECT_NE(error_of([&] { ParamReader::from_file((d / "self.yaml").string()); }).find("cycle"),
            std::string::npos);
}

TEST(ParamsOverlay, TooDeepChainIsAnError) {
  const fs::path d = fresh_dir("deep");
  write(d / "f0.yaml", "x: 0\n");
  for (int i = 1; i <= 10; ++i)
    write(d / ("f" + std::to_string(i) + ".yaml"), "base: f" + std::to_string(i - 1) + ".yaml\n");
  EXPECT_EQ(ParamReader::from_file((d / "f8.yaml").string()).get_int("x", 0, 9), 0);  // 8 bases
  const std::string msg = error_of([&] { ParamReader::from_file((d / "f9.yaml").string()); });
  EXPECT_NE(msg.find("more than 8 nested base files"), std::string::npos) << msg;
}

TEST(ParamsOverlay, UnknownKeyInsideTheOverlayIsStillRejected) {
  const fs::path d = fresh_dir("unknown");
  write(d / "base.yaml", kBase);
  write(d / "site.yaml", "base: base.yaml\nreplan: {terrain_fedback: false}\n");
  ParamReader r = ParamReader::from_file((d / "site.yaml").string());
  ParamReader replan = r.child("replan");
  replan.get_bool("terrain_feedback");
  replan.get_double("period_s", 0, 10);
  const std::string msg = error_of([&] { replan.finish(); });
  EXPECT_NE(msg.find("replan.terrain_fedback"), std::string::npos) << msg;
  EXPECT_NE(msg.find((d / "site.yaml").string()), std::string::npos) << msg;
  // An unread key of the base is reported too (at the top: drive, goal_m, name).
  const std::string top = error_of([&] { r.finish(); });
  EXPECT_NE(top.find("drive"), std::string::npos) << top;
  EXPECT_EQ(top.find("base"), std::string::npos) << top;
}

TEST(ParamsOverlay, DuplicateKeyInTheBaseIsAnError) {
  const fs::path d = fresh_dir("dup");
  write(d / "base.yaml", "a: 1\na: 2\n");
  write(d / "site.yaml", "base: base.yaml\nb: 1\n");
  const std::string msg = error_of([&] { ParamReader::from_file((d / "site.yaml").string()); });
  EXPECT_NE(msg.find("twice"), std::string::npos) << msg;
  EXPECT_NE(msg.find((d / "site.yaml").string() + ": base 'base.yaml'"), std::string::npos) << msg;
}

TEST(ParamsOverlay, PathsResolveBesideTheFileThatGaveThem) {
  const fs::path d = fresh_dir("paths");
  write(d / "shipped/maps/dtm.tif", "x");
  write(d / "site/site_mat.tif", "x");
  write(d / "shipped/base.yaml",
        "map:\n  dtm: maps/dtm.tif\n  materials: maps/none.tif\nfiles:\n  - {f: maps/dtm.tif}\n");
  write(d / "site/site.yaml", "base: ../shipped/base.yaml\nmap: {materials: site_mat.tif}\n");
  ParamReader r = ParamReader::from_file((d / "site/site.yaml").string());
  ParamReader m = r.child("map");
  EXPECT_EQ(m.get_existing_path("dtm"), (d / "shipped/maps/dtm.tif").lexically_normal().string());
  EXPECT_EQ(m.get_existing_path("materials"),
            (d / "site/site_mat.tif").lexically_normal().string());
  EXPECT_EQ(m.source_of("dtm"), (d / "shipped/base.yaml").lexically_normal().string());
  EXPECT_EQ(m.source_of("materials"), (d / "site/site.yaml").string());
  auto list = r.get_map_list("files");
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].get_path("f"), (d / "shipped/maps/dtm.tif").lexically_normal().string());
  // An error about a base's value names the overlay (what the process read) and the base.
  write(d / "site/site2.yaml", "base: ../shipped/base.yaml\n");
  ParamReader r2 = ParamReader::from_file((d / "site/site2.yaml").string());
  const std::string msg = error_of([&] { r2.child("map").get_existing_path("materials"); });
  EXPECT_NE(msg.find((d / "site/site2.yaml").string() + ": parameter 'map.materials' (from "),
            std::string::npos)
      << msg;
}

TEST(ParamsOverlay, FromStringDoesNotReadBase) {
  ParamReader r = ParamReader::from_string("base: planner.yaml\na: 1\n", "s.yaml");
  r.get_int("a", 0, 9);
  EXPECT_NE(error_of([&] { r.finish(); }).find("unknown parameter(s): base"), std::string::npos);
}
