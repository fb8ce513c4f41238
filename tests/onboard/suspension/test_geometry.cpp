#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include "polibot/suspension/geometry.hpp"

using namespace polibot::suspension;

namespace {
std::string geometry_text() {
  std::ifstream f(default_geometry_path());
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
// Replaces the first "key: value" on a line beginning with the key (after spaces).
std::string with_value(const std::string& text, const std::string& key, const std::string& value) {
  std::regex re("(\\n\\s*" + key + ":)\\s*[-0-9.]+");
  return std::regex_replace(text, re, "$1 " + value, std::regex_constants::format_first_only);
}
PolibotGeometry parse(const std::string& text) {
  polibot::core::ParamReader r = polibot::core::ParamReader::from_string(text, "test.yaml");
  return parse_geometry(r);
}
}  // namespace

TEST(SuspensionGeometry, LoadsShippedFile) {
  const PolibotGeometry g = load_geometry(default_geometry_path());
  EXPECT_NEAR(g.d_m[11], 0.198, 1e-12);
  EXPECT_GT(g.mass_kg, 0.0);
  EXPECT_NEAR(g.wheel_radius_m[1], 0.1, 1e-12);
}

TEST(SuspensionGeometry, CalibrationConfigurationClosesLoops) {
  const PolibotGeometry g = load_geometry(default_geometry_path());
  const ThesisPoints p = thesis_frame_points(g, g.calibration_config);
  EXPECT_NEAR(p[kPointP].x, 0.0, 1e-4);
  EXPECT_NEAR(p[kPointP].z, g.wheel_radius_m[3], 1e-4);
  EXPECT_NEAR(p[kPointM].z, g.wheel_radius_m[6], 1e-4);
  EXPECT_NEAR(p[kPointM].x - p[kPointP].x, g.first_to_last_road_wheel_m, 1e-4);
  const TrackGeometry t = compute_track(g, p);
  ASSERT_TRUE(t.valid);
  EXPECT_NEAR(t.length_m, g.track_length_m, 1e-4);
}

TEST(SuspensionGeometry, SideFrameIsMirroredThesisFrame) {
  const PolibotGeometry g = load_geometry(default_geometry_path());
  const ThesisPoints p = thesis_frame_points(g, g.calibration_config);
  const SideFramePoints s = side_frame_points(g, g.calibration_config);
  EXPECT_DOUBLE_EQ(s.wheel_center[5].x, -p[kPointM].x);  // W6 is behind: negative x forward
  EXPECT_LT(s.wheel_center[5].x, s.wheel_center[2].x);   // W3 ahead of W6
  EXPECT_GT(s.wheel_center[1].x, s.wheel_center[2].x);   // idler W2 ahead of W3
  EXPECT_DOUBLE_EQ(s.hinge_d.z, p[kPointD].z);
}

TEST(SuspensionGeometry, SegmentsAndArcsSumToLengthAndOneTurn) {
  PolibotGeometry g = load_geometry(default_geometry_path());
  const ThesisPoints p = thesis_frame_points(g, g.calibration_config);
  const TrackGeometry t = compute_track(g, p);
  double sum = 0.0;
  for (int i = 0; i < 6; ++i) sum += t.seg_length_m[i] + t.arc_m[i];
  EXPECT_NEAR(sum, t.length_m, 1e-12);
  // On flat ground the arcs turn the track by one full turn; the file's 1 um rounding can make
  // W4/W5 a kink with a turn of order 1e-6 rad, hence the tolerance.
  double turn = 0.0;
  for (int i = 0; i < 6; ++i) turn += t.arc_m[i] / g.wheel_radius_m[i + 1];
  EXPECT_NEAR(turn, 2.0 * M_PI, 1e-5);
}

TEST(SuspensionGeometry, MissingKeyIsNamed) {
  std::string text = std::regex_replace(geometry_text(), std::regex("\\n\\s*d9:[^\\n]*"), "\n");
  try {
    parse(text);
    FAIL() << "expected ParamError";
  } catch (const polibot::core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("dimensions_mm.d9"), std::string::npos) << e.what();
  }
}

TEST(SuspensionGeometry, InconsistentValueIsNamed) {
  const std::string text = with_value(geometry_text(), "d9", "250.0");
  try {
    parse(text);
    FAIL() << "expected ParamError";
  } catch (const polibot::core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("inconsistent"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("d9"), std::string::npos) << e.what();
  }
}

TEST(SuspensionGeometry, InconsistentTrackLengthIsNamed) {
  const std::string text = with_value(geometry_text(), "track_length_mm", "2100.0");
  try {
    parse(text);
    FAIL() << "expected ParamError";
  } catch (const polibot::core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("track_length_mm"), std::string::npos) << e.what();
  }
}

TEST(SuspensionGeometry, OutOfRangeIsNamed) {
  const std::string text = with_value(geometry_text(), "r3", "-5");
  try {
    parse(text);
    FAIL() << "expected ParamError";
  } catch (const polibot::core::ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("wheel_radius_mm.r3"), std::string::npos) << e.what();
  }
}

namespace {
double seg_line_distance(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double dx = b.x - a.x, dz = b.z - a.z;
  return std::fabs((c.x - a.x) * dz - (c.z - a.z) * dx) / std::hypot(dx, dz);
}
}  // namespace

TEST(SuspensionGeometry, ConvexLoopIsPolygonPerimeterPlusOneTurn) {
  // Equal wheels on a convex hexagon (counter-clockwise): L = perimeter + 2 pi r (B.18-B.24).
  const double r = 0.05;
  std::array<Vec2, 6> c;
  for (int i = 0; i < 6; ++i)
    c[i] = {std::cos(M_PI / 2 + i * M_PI / 3), std::sin(M_PI / 2 + i * M_PI / 3)};
  const TrackGeometry t = compute_track_loop(c, {r, r, r, r, r, r});
  ASSERT_TRUE(t.valid);
  EXPECT_NEAR(t.length_m, 6.0 + 2 * M_PI * r, 1e-12);
}

TEST(SuspensionGeometry, ConcaveIdlerUsesCrossedTangents) {
  // Idler (index 1) pulled inside the loop: the track runs on its outside (B.27-B.28).
  const double r = 0.05;
  std::array<Vec2, 6> c = {Vec2{0.3, 0.4},  Vec2{-0.05, 0.15}, Vec2{-0.3, 0.05},
                           Vec2{0.0, 0.05}, Vec2{0.3, 0.05},   Vec2{0.6, 0.05}};
  const std::array<double, 6> rad = {r, r, r, r, r, r};
  const TrackGeometry t = compute_track_loop(c, rad);
  ASSERT_TRUE(t.valid);
  EXPECT_EQ(t.wrap[1], WheelWrap::kOutside);
  // Every segment is tangent to both of its wheels and starts/ends on them.
  for (int k = 0; k < 6; ++k) {
    const int a = k, b = (k + 1) % 6;
    if (t.wrap[a] == WheelWrap::kKink || t.wrap[b] == WheelWrap::kKink) continue;
    EXPECT_NEAR(seg_line_distance(t.seg_start[k], t.seg_end[k], c[a]), r, 1e-12) << k;
    EXPECT_NEAR(seg_line_distance(t.seg_start[k], t.seg_end[k], c[b]), r, 1e-12) << k;
    EXPECT_NEAR(std::hypot(t.seg_start[k].x - c[a].x, t.seg_start[k].z - c[a].z), r, 1e-12);
    EXPECT_NEAR(std::hypot(t.seg_end[k].x - c[b].x, t.seg_end[k].z - c[b].z), r, 1e-12);
  }
  // The track tangent turns by one full turn: inside arcs minus outside arcs (2 pi wrap).
  double turn = 0.0;
  for (int i = 0; i < 6; ++i) turn += (t.wrap[i] == WheelWrap::kOutside ? -1 : 1) * t.arc_m[i] / r;
  EXPECT_NEAR(turn, 2 * M_PI, 1e-9);
}

TEST(SuspensionGeometry, LiftedMiddleWheelBecomesAKinkAndLengthIsContinuous) {
  const double r = 0.065;
  auto loop = [&](double lift) {
    std::array<Vec2, 6> c = {Vec2{0.3, 0.3},      Vec2{-0.1, 0.12}, Vec2{0.0, r},
                             Vec2{0.2, r + lift}, Vec2{0.4, r},     Vec2{0.63, r}};
    return compute_track_loop(c, {0.1, 0.04, r, r, r, r});
  };
  const TrackGeometry up = loop(1e-3), flat = loop(0.0), down = loop(-1e-3);
  EXPECT_EQ(up.wrap[3], WheelWrap::kKink);
  EXPECT_EQ(down.wrap[3], WheelWrap::kInside);
  EXPECT_GT(down.arc_m[3], 0.0);
  // Both sides lengthen the track by a second-order amount: no jump at the transition.
  EXPECT_NEAR(up.length_m, flat.length_m, 1e-4);
  EXPECT_NEAR(down.length_m, flat.length_m, 1e-4);
  EXPECT_GE(up.length_m, flat.length_m - 1e-12);
  EXPECT_GE(down.length_m, flat.length_m - 1e-12);
}
