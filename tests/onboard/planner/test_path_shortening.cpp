// Path shortening (issue 13 item 4, path_shortening.hpp): the chosen HAPF streamline made shorter
// within the same clearance. One behaviour per test; the raw paths are real planner streamlines on
// the shipped MovingAI maps and on seeded random fields, or hand-made polylines.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "polibot/core/alloc_counter.hpp"
#include "polibot/maps/hard_maps.hpp"
#include "polibot/maps/movingai.hpp"
#include "polibot/planner/grid_search.hpp"
#include "polibot/planner/hapf.hpp"
#include "polibot/planner/path_shortening.hpp"
#include "polibot/planner/traversability.hpp"

namespace pp = polibot::planner;
namespace maps = polibot::maps;
using Path = std::vector<std::array<double, 2>>;

namespace {

class NoSinkage : public pp::SinkageModel {
 public:
  double sinkage_m(double, double, int) const override { return 0.0; }
};

struct Case {
  std::string what;
  pp::PlanningGrid grid;
  Path raw;        // the planner's best candidate (raw streamline)
  double optimal;  // 8-connected optimum under the rule, cells
};

// Raw streamlines of the planner (shortening off) on the shipped MovingAI maps and on two seeded
// 25 % random fields (computed once).
const std::vector<Case>& cases() {
  static const std::vector<Case> all = [] {
    std::vector<Case> out;
    NoSinkage ns;
    pp::HapfParams hp;
    hp.shorten.enabled = false;
    auto add = [&](const std::string& what, const pp::PlanningGrid& g, int sr, int sc, int gr,
                   int gc) {
      pp::GlobalPlanner planner(g.rows, g.cols);
      const double st[2] = {sc + 0.5, sr + 0.5}, gl[2] = {gc + 0.5, gr + 0.5};
      const auto plan = planner.plan(g, st, gl, hp, ns);
      if (!plan.best_path()) return;
      const auto opt = pp::grid_shortest_path(g, pp::TraversabilityRule{}, sr, sc, gr, gc);
      out.push_back({what, g, plan.best_path()->points, opt.found ? opt.length_cells : NAN});
    };
    for (const char* m : {"wall_gap", "zigzag", "rooms"}) {
      const std::string base = std::string(POLIBOT_SOURCE_DIR) + "/tests/onboard/planner/data/" + m;
      const auto mai = maps::load_movingai_map(base + ".map");
      const auto g = pp::make_planning_grid(maps::to_planner_grid(mai), mai.height, mai.width, 1.0);
      int k = 0;
      for (const auto& s : maps::load_movingai_scen(base + ".scen")) {
        double x0, y0, x1, y1;
        maps::from_movingai_point(mai, s.start_x + 0.5, s.start_y + 0.5, 1.0, &x0, &y0);
        maps::from_movingai_point(mai, s.goal_x + 0.5, s.goal_y + 0.5, 1.0, &x1, &y1);
        add(std::string(m) + " query " + std::to_string(k++), g, g.row_of(y0), g.col_of(x0),
            g.row_of(y1), g.col_of(x1));
      }
    }
    for (uint64_t seed : {3u, 4u}) {
      const int n = 64;
      const auto obs = maps::random_obstacle_map(n, n, 0.25, seed);
      const auto g = pp::make_planning_grid(obs, n, n, 1.0);
      int k = 0;
      for (const auto& q : maps::random_queries(obs, n, n, 6, seed + 1000))
        add("random seed " + std::to_string(seed) + " query " + std::to_string(k++), g, q[0], q[1],
            q[2], q[3]);
    }
    return out;
  }();
  return all;
}

pp::PlanningGrid empty_grid(int n) {
  return pp::make_planning_grid(std::vector<uint8_t>(static_cast<size_t>(n) * n, 0), n, n, 1.0);
}

// A wall along row 20 from column 0 to 29 on a 40 x 40 map (open at the right).
pp::PlanningGrid wall_grid() {
  const int n = 40;
  std::vector<uint8_t> obs(n * n, 0);
  for (int c = 0; c < 30; ++c) obs[20 * n + c] = 1;
  return pp::make_planning_grid(obs, n, n, 1.0);
}

}  // namespace

TEST(PathShortening, RealStreamlinesAreAvailable) {
  ASSERT_GE(cases().size(), 25u);  // 18 MovingAI queries + random-field queries
}

TEST(PathShortening, NeverLongerThanTheRawStreamline) {
  for (const auto& c : cases()) {
    pp::ShortenStats st;
    const Path out = pp::shorten_path(c.grid, c.raw, 1.0, &st);
    ASSERT_EQ(st.status, pp::ShortenStatus::kOk) << c.what;
    EXPECT_LE(pp::polyline_length_m(out), pp::polyline_length_m(c.raw) + 1e-9) << c.what;
    EXPECT_NEAR(st.length_out_m, pp::polyline_length_m(out), 1e-9) << c.what;
  }
}

// Default: never closer than the rule's clearance, nor than the streamline itself where it had
// less.
TEST(PathShortening, NeverCloserThanTheRuleOrTheRawStreamlinesMinimum) {
  for (const auto& c : cases()) {
    const Path out = pp::shorten_path(c.grid, c.raw, 1.0);
    const double raw_min = pp::polyline_min_clearance_cells(c.grid, c.raw);
    EXPECT_GE(pp::polyline_min_clearance_cells(c.grid, out), std::min(1.0, raw_min) - 1e-9)
        << c.what;
  }
}

// keep_streamline_min_clearance: never closer than the raw streamline's minimum, even where that
// is more than the rule asks.
TEST(PathShortening, KeepingTheStreamlinesClearanceNeverGoesBelowTheRawMinimum) {
  pp::ShortenParams p;
  p.keep_streamline_min_clearance = true;
  for (const auto& c : cases()) {
    const Path out = pp::shorten_path(c.grid, c.raw, 1.0, nullptr, p);
    const double raw_min = pp::polyline_min_clearance_cells(c.grid, c.raw);
    EXPECT_GE(pp::polyline_min_clearance_cells(c.grid, out), raw_min - 1e-9) << c.what;
    EXPECT_LE(pp::polyline_length_m(out), pp::polyline_length_m(c.raw) + 1e-9) << c.what;
  }
}

TEST(PathShortening, ReportedClearancesMatchAnIndependentMeasurement) {
  for (const auto& c : cases()) {
    pp::ShortenStats st;
    const Path out = pp::shorten_path(c.grid, c.raw, 1.0, &st);
    EXPECT_NEAR(st.clearance_in_cells, pp::polyline_min_clearance_cells(c.grid, c.raw), 1e-9);
    EXPECT_NEAR(st.clearance_out_cells, pp::polyline_min_clearance_cells(c.grid, out), 1e-9);
  }
}

TEST(PathShortening, EveryOutputSegmentTouchesOnlyFreeCells) {
  for (const auto& c : cases()) {
    const Path out = pp::shorten_path(c.grid, c.raw, 1.0);
    for (size_t i = 0; i + 1 < out.size(); ++i) {
      bool free = false;
      pp::segment_clearance_cells(c.grid, out[i], out[i + 1], 1.0, &free);
      EXPECT_TRUE(free) << c.what << " segment " << i;
    }
  }
}

// Independent of the shortener's own exact distance: dense samples, brute force over all cells.
TEST(PathShortening, DenseSamplesKeepTheRulesClearance) {
  for (const auto& c : cases()) {
    if (c.what.rfind("rooms", 0) != 0) continue;  // one map is enough for the brute force
    const Path out = pp::shorten_path(c.grid, c.raw, 1.0);
    const auto& g = c.grid;
    double worst = 1e9;
    for (size_t i = 0; i + 1 < out.size(); ++i)
      for (int q = 0; q <= 50; ++q) {
        const double x = out[i][0] + (out[i + 1][0] - out[i][0]) * q / 50.0;
        const double y = out[i][1] + (out[i + 1][1] - out[i][1]) * q / 50.0;
        for (int r = 0; r < g.rows; ++r)
          for (int cc = 0; cc < g.cols; ++cc)
            if (g.obstacle[g.index(r, cc)])
              worst = std::min(worst, std::hypot(cc + 0.5 - x, r + 0.5 - y));
      }
    EXPECT_GE(worst, 1.0 - 1e-9) << c.what;
  }
}

TEST(PathShortening, EndpointsAreKeptExactly) {
  for (const auto& c : cases()) {
    const Path out = pp::shorten_path(c.grid, c.raw, 1.0);
    ASSERT_GE(out.size(), 2u) << c.what;
    EXPECT_EQ(out.front(), c.raw.front()) << c.what;
    EXPECT_EQ(out.back(), c.raw.back()) << c.what;
  }
}

TEST(PathShortening, MedianOnTheMovingAiMapsBeatsTheEightConnectedOptimum) {
  std::vector<double> raw, shortened;
  for (const auto& c : cases()) {
    if (c.what.rfind("random", 0) == 0 || !std::isfinite(c.optimal)) continue;
    raw.push_back(pp::polyline_length_m(c.raw) / c.optimal);
    shortened.push_back(pp::polyline_length_m(pp::shorten_path(c.grid, c.raw, 1.0)) / c.optimal);
  }
  ASSERT_EQ(shortened.size(), 18u);
  std::sort(raw.begin(), raw.end());
  std::sort(shortened.begin(), shortened.end());
  const double med = 0.5 * (shortened[8] + shortened[9]);
  EXPECT_LE(med, 0.97) << "raw median " << 0.5 * (raw[8] + raw[9]);
}

TEST(PathShortening, EmptyMapGivesTheStraightSegment) {
  const auto g = empty_grid(40);
  Path zig;
  for (int k = 0; k <= 30; ++k) zig.push_back({5.5 + k, 5.5 + (k % 2 ? 3.0 : 0.0) + 0.8 * k});
  pp::ShortenStats st;
  const Path out = pp::shorten_path(g, zig, 1.0, &st);
  ASSERT_EQ(st.status, pp::ShortenStatus::kOk);
  EXPECT_EQ(st.vertices, 2);
  const double straight = std::hypot(zig.back()[0] - zig[0][0], zig.back()[1] - zig[0][1]);
  EXPECT_NEAR(pp::polyline_length_m(out), straight, 1e-9);
  for (const auto& p : out) {  // every point on the line start-goal
    const double cross = (zig.back()[0] - zig[0][0]) * (p[1] - zig[0][1]) -
                         (zig.back()[1] - zig[0][1]) * (p[0] - zig[0][0]);
    EXPECT_NEAR(cross / straight, 0.0, 1e-9);
  }
}

TEST(PathShortening, OutputIsResampledAtTheConfiguredSpacing) {
  const auto g = empty_grid(40);
  Path zig;
  for (int k = 0; k <= 120; ++k) zig.push_back({5.5 + 0.25 * k, 5.5 + (k % 2 ? 0.5 : 0.0)});
  pp::ShortenParams p;
  p.resample_cells = 0.5;
  const Path out = pp::shorten_path(g, zig, 1.0, nullptr, p);
  ASSERT_GE(out.size(), 3u);
  EXPECT_LE(out.size(), zig.size());  // never more points than the input (the planner's buffers)
  for (size_t i = 0; i + 1 < out.size(); ++i)
    EXPECT_LE(std::hypot(out[i + 1][0] - out[i][0], out[i + 1][1] - out[i][1]), 0.5 + 1e-9);
}

TEST(PathShortening, DetourAroundAWallStaysADetour) {
  const auto g = wall_grid();
  const Path detour = {{5.5, 10.5}, {33.5, 18.5}, {33.5, 22.5}, {5.5, 30.5}};
  const Path out = pp::shorten_path(g, detour, 1.0);
  double max_x = 0;
  for (const auto& p : out) max_x = std::max(max_x, p[0]);
  EXPECT_GE(max_x, 30.5 - 1e-9);  // still around the wall end (column 29, centre x = 29.5)
  EXPECT_LT(pp::polyline_length_m(out), pp::polyline_length_m(detour));
  EXPECT_GE(pp::polyline_min_clearance_cells(g, out), 1.0 - 1e-9);
}

TEST(PathShortening, ForeignSegmentThroughAnObstacleIsKeptNotShortenedAcross) {
  const auto g = wall_grid();
  // The middle segment crosses the wall (not a planner path): it is kept as it is.
  const Path bad = {{5.5, 10.5}, {10.5, 15.5}, {10.5, 25.5}, {5.5, 30.5}};
  pp::ShortenStats st;
  const Path out = pp::shorten_path(g, bad, 1.0, &st);
  ASSERT_EQ(st.status, pp::ShortenStatus::kOk);
  bool kept = false;
  for (size_t i = 0; i + 1 < out.size(); ++i)
    kept = kept || (out[i] == bad[1] && out[i + 1] == bad[2]);
  EXPECT_TRUE(kept);
}

TEST(PathShortening, NoPointsIsTooFewPoints) {
  const auto g = empty_grid(10);
  pp::ShortenStats st;
  const Path out = pp::shorten_path(g, {}, 1.0, &st);
  EXPECT_EQ(st.status, pp::ShortenStatus::kTooFewPoints);
  EXPECT_TRUE(out.empty());
}

TEST(PathShortening, OnePointIsTooFewPointsAndReturnedAsItIs) {
  const auto g = empty_grid(10);
  pp::ShortenStats st;
  const Path one = {{2.5, 3.5}};
  const Path out = pp::shorten_path(g, one, 1.0, &st);
  EXPECT_EQ(st.status, pp::ShortenStatus::kTooFewPoints);
  EXPECT_EQ(out, one);
}

TEST(PathShortening, TwoPointsKeepTheSegment) {
  const auto g = empty_grid(10);
  pp::ShortenStats st;
  const Path two = {{2.5, 3.5}, {7.25, 8.0}};
  const Path out = pp::shorten_path(g, two, 1.0, &st);
  EXPECT_EQ(st.status, pp::ShortenStatus::kOk);
  EXPECT_EQ(out, two);
}

TEST(PathShortening, NanPointIsAClearErrorAndNoOutput) {
  const auto g = empty_grid(10);
  pp::PathShortener s(8);
  Path out = {{1, 1}};
  const Path bad = {{2.5, 3.5}, {std::nan(""), 4.0}, {7.5, 7.5}};
  pp::ShortenStats st;
  EXPECT_EQ(s.shorten(g, bad.data(), bad.size(), 1.0, {}, &out, &st),
            pp::ShortenStatus::kNonFinite);
  EXPECT_EQ(st.status, pp::ShortenStatus::kNonFinite);
  EXPECT_TRUE(out.empty());
  EXPECT_STREQ(pp::shorten_status_name(st.status), "NON_FINITE_POINT");
}

TEST(PathShortening, InfinitePointIsAClearError) {
  const auto g = empty_grid(10);
  pp::PathShortener s(8);
  Path out;
  const Path bad = {{2.5, 3.5}, {4.0, std::numeric_limits<double>::infinity()}};
  EXPECT_EQ(s.shorten(g, bad.data(), bad.size(), 1.0, {}, &out), pp::ShortenStatus::kNonFinite);
}

TEST(PathShortening, OffMapPointIsAClearError) {
  const auto g = empty_grid(10);
  pp::PathShortener s(8);
  Path out;
  const Path bad = {{2.5, 3.5}, {12.0, 4.0}, {7.5, 7.5}};
  EXPECT_EQ(s.shorten(g, bad.data(), bad.size(), 1.0, {}, &out), pp::ShortenStatus::kOffMap);
  EXPECT_TRUE(out.empty());
}

TEST(PathShortening, BadGridOrClearanceIsABadArgument) {
  pp::PathShortener s(8);
  Path out;
  const Path two = {{2.5, 3.5}, {7.5, 7.5}};
  pp::PlanningGrid none;
  EXPECT_EQ(s.shorten(none, two.data(), two.size(), 1.0, {}, &out),
            pp::ShortenStatus::kBadArgument);
  const auto g = empty_grid(10);
  EXPECT_EQ(s.shorten(g, two.data(), two.size(), std::nan(""), {}, &out),
            pp::ShortenStatus::kBadArgument);
  EXPECT_EQ(s.shorten(g, two.data(), two.size(), -1.0, {}, &out), pp::ShortenStatus::kBadArgument);
  pp::ShortenParams p;
  p.resample_cells = -0.5;
  EXPECT_EQ(s.shorten(g, two.data(), two.size(), 1.0, p, &out), pp::ShortenStatus::kBadArgument);
}

TEST(PathShortening, SameInputGivesBitIdenticalOutput) {
  const auto& c = cases().back();
  pp::PathShortener reused(4);
  Path a, b;
  reused.shorten(c.grid, c.raw.data(), c.raw.size(), 1.0, {}, &a);
  reused.shorten(c.grid, cases().front().raw.data(), cases().front().raw.size(), 1.0, {}, &b);
  reused.shorten(c.grid, c.raw.data(), c.raw.size(), 1.0, {}, &b);  // reused buffers
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, pp::shorten_path(c.grid, c.raw, 1.0));  // a fresh shortener
}

TEST(PathShortening, ReservedShortenerDoesNotAllocate) {
  const auto& c = cases().front();
  pp::PathShortener s(c.raw.size());
  Path out;
  out.reserve(c.raw.size());
  polibot::core::AllocationScope scope;
  s.shorten(c.grid, c.raw.data(), c.raw.size(), 1.0, {}, &out);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GE(out.size(), 2u);
}

TEST(PathShortening, PlannerFollowsTheShortenedPathWhenEnabled) {
  const auto& c = cases().front();
  NoSinkage ns;
  pp::GlobalPlanner planner(c.grid.rows, c.grid.cols);
  const double st[2] = {c.raw.front()[0], c.raw.front()[1]};
  const double gl[2] = {c.raw.back()[0], c.raw.back()[1]};
  pp::HapfParams hp;
  hp.shorten.enabled = true;
  const auto plan = planner.plan(c.grid, st, gl, hp, ns);
  ASSERT_EQ(plan.status, pp::PlanStatus::kOk);
  EXPECT_EQ(plan.shorten_stats.status, pp::ShortenStatus::kOk);
  ASSERT_FALSE(plan.shortened.empty());
  EXPECT_EQ(&plan.path(), &plan.shortened);
  EXPECT_LE(plan.shortened_metrics.length_m, plan.best_path()->metrics.length_m + 1e-9);
  EXPECT_EQ(plan.shortened, pp::shorten_path(c.grid, plan.best_path()->points, 1.0));
}

TEST(PathShortening, PlannerByDefaultFollowsTheRawStreamline) {
  const auto& c = cases().front();
  NoSinkage ns;
  pp::GlobalPlanner planner(c.grid.rows, c.grid.cols);
  const pp::HapfParams hp;  // hapf.shorten.enabled false (planner.yaml)
  const double st[2] = {c.raw.front()[0], c.raw.front()[1]};
  const double gl[2] = {c.raw.back()[0], c.raw.back()[1]};
  const auto plan = planner.plan(c.grid, st, gl, hp, ns);
  ASSERT_EQ(plan.status, pp::PlanStatus::kOk);
  EXPECT_TRUE(plan.shortened.empty());
  EXPECT_EQ(plan.path(), plan.best_path()->points);
}

namespace {
// The strict reading of issue 13 item 4 as the planner runs it (HapfParams::shorten.all_candidates
// with keep_streamline_min_clearance): every candidate shortened, the choice made among them.
pp::HapfParams all_candidates_params() {
  pp::HapfParams hp;
  hp.shorten.enabled = true;
  hp.shorten.keep_streamline_min_clearance = true;
  hp.shorten.all_candidates = true;
  return hp;
}

pp::GlobalPlan plan_all(const Case& c) {
  NoSinkage ns;
  pp::GlobalPlanner planner(c.grid.rows, c.grid.cols);
  const double st[2] = {c.raw.front()[0], c.raw.front()[1]};
  const double gl[2] = {c.raw.back()[0], c.raw.back()[1]};
  return planner.plan(c.grid, st, gl, all_candidates_params(), ns);
}
}  // namespace

TEST(PathShortening, AllCandidatesStrictMedianOnTheMovingAiMapsBeatsTheEightConnectedOptimum) {
  std::vector<double> ratio;
  for (const auto& c : cases()) {
    if (c.what.rfind("random", 0) == 0 || !std::isfinite(c.optimal)) continue;
    const auto plan = plan_all(c);
    ASSERT_EQ(plan.status, pp::PlanStatus::kOk) << c.what;
    ratio.push_back(pp::polyline_length_m(plan.path()) / c.optimal);
  }
  ASSERT_EQ(ratio.size(), 18u);
  std::sort(ratio.begin(), ratio.end());
  EXPECT_LE(0.5 * (ratio[8] + ratio[9]), 0.97);
}

TEST(PathShortening, AllCandidatesPathIsNeverBelowItsOwnStreamlinesClearance) {
  for (const auto& c : cases()) {
    const auto plan = plan_all(c);
    ASSERT_EQ(plan.status, pp::PlanStatus::kOk) << c.what;
    const double raw = pp::polyline_min_clearance_cells(c.grid, plan.best_path()->points);
    EXPECT_GE(pp::polyline_min_clearance_cells(c.grid, plan.path()), raw - 1e-9) << c.what;
  }
}

TEST(PathShortening, AllCandidatesChoiceIsTheLowestCostAmongTheShortenedPaths) {
  for (const auto& c : cases()) {
    const auto plan = plan_all(c);
    ASSERT_EQ(plan.status, pp::PlanStatus::kOk) << c.what;
    std::vector<pp::PathMetrics> m;
    std::vector<int> index;
    for (size_t i = 0; i < plan.candidates.size(); ++i)
      if (plan.candidates[i].reached_goal) {
        // Measured again from the followed points, not taken from the planner's own figures.
        const auto& k = plan.candidates[i];
        m.push_back(pp::path_metrics(c.grid, k.path(), NoSinkage{}));
        index.push_back(static_cast<int>(i));
      }
    std::vector<double> totals(m.size());
    const int b = pp::best_of_pooled(m.data(), static_cast<int>(m.size()),
                                     all_candidates_params().weights, totals.data());
    ASSERT_GE(b, 0) << c.what;
    EXPECT_NEAR(totals[b], totals[std::find(index.begin(), index.end(), plan.best) - index.begin()],
                1e-12)
        << c.what;
    EXPECT_EQ(plan.path(), plan.candidates[plan.best].shortened) << c.what;
  }
}

TEST(PathShortening, AllCandidatesReservedPlanDoesNotAllocate) {
  const auto& c = cases().front();
  NoSinkage ns;
  pp::GlobalPlanner planner(c.grid.rows, c.grid.cols);
  const auto hp = all_candidates_params();
  pp::GlobalPlan plan;
  planner.reserve_plan(hp, &plan);
  const double st[2] = {c.raw.front()[0], c.raw.front()[1]};
  const double gl[2] = {c.raw.back()[0], c.raw.back()[1]};
  planner.plan(c.grid, st, gl, hp, ns, &plan);  // first plan: the solver's setup
  polibot::core::AllocationScope scope;
  planner.plan(c.grid, st, gl, hp, ns, &plan);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_FALSE(plan.shortened.empty());
}

namespace {
// An empty 40 x 40 grid with a square of cells (rows and columns 10..29) that are steep (Sl 0.3,
// under any slope limit, not obstacles) or of sand; an L-shaped input around it on flat paved
// ground; the straight chord crosses it.
pp::PlanningGrid grid_with_square(bool steep) {
  auto g = empty_grid(40);
  for (int r = 10; r < 30; ++r)
    for (int c = 10; c < 30; ++c) {
      if (steep) g.sl[g.index(r, c)] = 0.3f;
      if (!steep) g.material[g.index(r, c)] = polibot::maps::kMaterialSand;
    }
  return g;
}
const Path kAroundTheSquare = {{5.5, 5.5}, {5.5, 34.5}, {34.5, 34.5}};

// The largest Sl / material of the cells under dense samples (0.01 cell apart) of the path.
std::array<double, 2> worst_terrain(const pp::PlanningGrid& g, const Path& p) {
  std::array<double, 2> w{0, 0};
  for (size_t i = 0; i + 1 < p.size(); ++i)
    for (int q = 0; q <= 4000; ++q) {
      const double s = q / 4000.0;
      const int r = g.row_of(p[i][1] + s * (p[i + 1][1] - p[i][1]));
      const int c = g.col_of(p[i][0] + s * (p[i + 1][0] - p[i][0]));
      w[0] = std::max(w[0], static_cast<double>(g.sl[g.index(r, c)]));
      w[1] = std::max(w[1], static_cast<double>(g.material[g.index(r, c)]));
    }
  return w;
}
}  // namespace

TEST(PathShortening, TerrainHoldNeverCutsAcrossSteeperCellsThanTheStreamlineCrossed) {
  const auto g = grid_with_square(true);
  ASSERT_EQ(worst_terrain(g, kAroundTheSquare)[0], 0.0);
  pp::ShortenParams p;  // hold_terrain by default
  const Path out = pp::shorten_path(g, kAroundTheSquare, 1.0, nullptr, p);
  EXPECT_EQ(worst_terrain(g, out)[0], 0.0);
  EXPECT_LT(pp::polyline_length_m(out), pp::polyline_length_m(kAroundTheSquare));
}

TEST(PathShortening, TerrainHoldNeverCutsAcrossSofterSoilThanTheStreamlineCrossed) {
  const auto g = grid_with_square(false);
  ASSERT_EQ(worst_terrain(g, kAroundTheSquare)[1], 0.0);
  const Path out = pp::shorten_path(g, kAroundTheSquare, 1.0);
  EXPECT_EQ(worst_terrain(g, out)[1], 0.0);
  EXPECT_LT(pp::polyline_length_m(out), pp::polyline_length_m(kAroundTheSquare));
}

TEST(PathShortening, WithoutTheTerrainHoldTheChordCrossesTheSteepCells) {
  const auto g = grid_with_square(true);
  pp::ShortenParams p;
  p.hold_terrain = false;
  const Path out = pp::shorten_path(g, kAroundTheSquare, 1.0, nullptr, p);
  EXPECT_GT(worst_terrain(g, out)[0], 0.0);  // the test above is not vacuous
}

TEST(PathShortening, MetricClearanceIsKeptWhereTheStreamlineHadIt) {
  const auto g = wall_grid();
  const Path detour = {{5.5, 10.5}, {33.5, 18.5}, {33.5, 22.5}, {5.5, 30.5}};
  const double raw = pp::polyline_min_clearance_cells(g, detour);
  ASSERT_GE(raw, 2.0);
  pp::ShortenParams p;
  p.min_clearance_m = 2.0;  // 1 m cells: 2 cells
  const Path out = pp::shorten_path(g, detour, 1.0, nullptr, p);
  EXPECT_GE(pp::polyline_min_clearance_cells(g, out), 2.0 - 1e-9);
  EXPECT_LT(pp::polyline_length_m(out), pp::polyline_length_m(detour));
}

TEST(PathShortening, TerrainHoldChangesNothingOnFlatSingleMaterialMaps) {
  pp::ShortenParams off;
  off.hold_terrain = false;
  for (const auto& c : cases()) {  // MovingAI and random fields: flat, paved
    const Path with = pp::shorten_path(c.grid, c.raw, 1.0);
    const Path without = pp::shorten_path(c.grid, c.raw, 1.0, nullptr, off);
    EXPECT_EQ(with, without) << c.what;
  }
}
