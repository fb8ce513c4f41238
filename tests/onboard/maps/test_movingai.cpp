// MovingAI .map/.scen readers and the conversion to the planner's row convention.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "polibot/maps/movingai.hpp"

namespace maps = polibot::maps;

namespace {
std::string write(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST(MovingAi, ReadsMapWithItsOwnConvention) {
  const auto p = write("pb_t1.map", "type octile\nheight 3\nwidth 4\nmap\n@...\n.T..\n...G\n");
  const auto m = maps::load_movingai_map(p);
  EXPECT_EQ(m.width, 4);
  EXPECT_EQ(m.height, 3);
  EXPECT_TRUE(m.is_blocked(0, 0));
  EXPECT_TRUE(m.is_blocked(1, 1));
  EXPECT_FALSE(m.is_blocked(3, 2));
  const auto g = maps::to_planner_grid(m);
  EXPECT_EQ(g[2 * 4 + 0], 1);  // top line is the highest planner row
  EXPECT_EQ(g[0 * 4 + 0], 0);
  double mx, my;
  maps::from_movingai_point(m, 0.5, 0.5, 1.0, &mx, &my);
  EXPECT_DOUBLE_EQ(my, 2.5);
}

TEST(MovingAi, ShortLineIsAnError) {
  const auto p = write("pb_t2.map", "type octile\nheight 2\nwidth 4\nmap\n....\n..\n");
  EXPECT_THROW(maps::load_movingai_map(p), std::runtime_error);
}

TEST(MovingAi, ReadsScenarios) {
  const auto p = write("pb_t3.scen", "version 1\n0\tx.map\t4\t3\t1\t2\t3\t0\t2.82842712\n");
  const auto s = maps::load_movingai_scen(p);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].start_x, 1);
  EXPECT_EQ(s[0].goal_y, 0);
  EXPECT_NEAR(s[0].optimal_length, 2.82842712, 1e-9);
}

TEST(MovingAi, ShippedMapsLoad) {
  int n = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(POLIBOT_SOURCE_DIR "/tests/onboard/planner/data")) {
    if (e.path().extension() != ".map") continue;
    const auto m = maps::load_movingai_map(e.path().string());
    EXPECT_GT(m.width, 0);
    ++n;
  }
  EXPECT_GT(n, 0);
}
