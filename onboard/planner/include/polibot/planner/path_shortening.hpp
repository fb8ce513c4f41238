#pragma once
// Path post-processing (issue 13 item 4), library polibot_planner: the chosen HAPF streamline made
// shorter within the same traversability constraint, then lightly smoothed and resampled so that
// the drive's pure pursuit and the local planner (which both look up the nearest path point) can
// follow it. Pure algorithm: no LCM, no CAN, no clock.
//
// Units: points in map metres (planning_grid.hpp frame: origin at the lower-left corner, row 0 =
// lowest y); clearances in cells (cell widths), measured as PlanningGrid::clearance is: the
// distance to the nearest obstacle cell centre. Obstacle cells include the cells over the slope
// limit and of unknown height (Eq. 3.47, make_planning_grid), and the slope along any heading is at
// most the cell's slope magnitude Sl, so a path that never enters an obstacle cell respects the
// slope limit wherever the grid has slope information.
//
// Constraint (exact, not sampled): every segment of the output
//  - enters no obstacle cell and never leaves the map (supercover traversal of the segment: every
//    cell it touches, both side cells at an exact corner crossing), and
//  - keeps, at every point, a clearance >= need, where for a segment that replaces the input's
//    points i..j: need = min(min_clearance_cells, c_ij), c_ij = the input's smallest clearance over
//    its segments i..j-1 (exact point-to-segment distances to the obstacle centres, capped at
//    kClearanceCapCells). With keep_streamline_min_clearance, need = max(c_in, that), c_in = the
//    smallest clearance over the whole input.
//  - with ShortenParams::hold_terrain (default), touches no cell whose slope magnitude Sl is above,
//    or whose material rank (paved / unknown 0, gravel 1, sand 2) is above, the largest over the
//    cells (same supercover) of the input's segments i..j-1 it replaces (for corners moved by the
//    relaxation and the Chaikin cuts the caps of the segments they replace, combined as the need
//    terms are): the shortened path never trades the streamline's slope or soil for length;
//  - with ShortenParams::min_clearance_m > 0, min_clearance_cells in the need terms is raised to
//    max(min_clearance_cells, min_clearance_m / resolution_m).
// Hence the output keeps the traversability rule's clearance (traversability.hpp) wherever the
// input did, is never closer than the input where the input itself had less, and min clearance
// out >= min(min_clearance_cells, min clearance in); with keep_streamline_min_clearance, min
// clearance out >= min clearance in (less shortening: the streamlines keep more than the rule
// through gaps). Input segments that violate the rule themselves (a foreign polyline through an
// obstacle) are kept unchanged, never shortened across.
//
// Steps: (1) greedy string pulling over the input points (from each kept point the farthest later
// point reachable by an acceptable segment, by doubling then bisection over the index; every kept
// segment is checked); (2) corners inserted <= 2 cells apart, then up to relax_passes passes of
// relaxation: a corner is removed when its neighbours' chord is acceptable, else pulled toward
// that chord by bisection (|a-p|+|p-b| is convex along the pull with its minimum on the chord, so
// it decreases monotonically), else slid along one of its own segments (triangle inequality);
// every accepted move shortens; (3) smoothing_passes passes of checked Chaikin corner cutting (1/4,
// else 1/8 of the two adjacent segments; a cut that is not acceptable leaves the corner), each but
// the last followed by step 2's relaxation again; (4) resampling at <= resample_cells (widened
// when needed so that the output has at most as many points as the input).
// Each step only shortens: length out <= length in. The first and last points are kept exactly.
// Corners where the path touches an obstacle's clearance stay sharp (rounding them inward would
// break the clearance, outward would lengthen the path); the drive turns there (pure pursuit with
// its lookahead, turn in place over turn_in_place_deg).
//
// Preconditions: grid.rows, cols > 0, resolution_m > 0, clearance layer of rows*cols
// (make_planning_grid / update_clearance); points finite and on the map. Violations are a status,
// never an exception or a crash; the output is then empty (kTooFewPoints: a copy of the input).
//
// Determinism and memory: the result depends only on the inputs (no randomness, no clock, fixed
// iteration order). Work space grows with the input only; after reserve(n) an input of <= n points
// is shortened without heap allocation (out must have capacity >= n too). Time: O(n log n) segment
// checks in (1), at most relax_passes * vertices * 33 per relaxation in (2); each check is linear
// in the segment length (cells touched, a (2 need + 3)^2 window where the distance transform says
// an obstacle may be within need).
#include <array>
#include <cstddef>
#include <vector>

#include "polibot/planner/planning_grid.hpp"

namespace polibot::planner {

// Exact clearances beyond this (cells) are reported as this (bounds the search window).
constexpr double kClearanceCapCells = 64.0;

struct ShortenParams {  // defaults = onboard/planner/params/planner.yaml, hapf.shorten
  // The planner (GlobalPlanner::plan) shortens its best candidate and the node follows that.
  // Off: with hold_terrain (+ keep_streamline_min_clearance, all_candidates) the demo map's closed
  // loop reaches the goal faster on seeds 1-3, but with terrain feedback on mars_hidden_sand the
  // shortened avoiding options lose badly (seed 1 stuck; 2026-12-23, onboard/planner/README.md,
  // "Path shortening").
  bool enabled = false;
  int relax_passes = 24;        // step 2: vertex relaxation passes (0 = string pulling only)
  int smoothing_passes = 2;     // step 3: checked Chaikin passes (0 = none)
  double resample_cells = 0.5;  // step 4: output point spacing (0 = the corners only)
  // false: need = min(rule, c_ij) (the rule's clearance, or less where the input had less);
  // true: need = max(c_in, min(rule, c_ij)) (also never below the input's smallest clearance).
  bool keep_streamline_min_clearance = false;
  // false: only the best candidate (by Eq. 3.55 on the raw streamlines) is shortened.
  // true: every candidate that reached the goal is shortened (each held to its own clearances as
  // above) and the choice by cost (Eq. 3.55) is made among the shortened paths, so a streamline
  // that passes a gap closer (and was longer raw) can win once both are pulled tight. With
  // keep_streamline_min_clearance, every path is still never below the clearance of the streamline
  // it came from (measured on the MovingAI maps: onboard/planner/README.md "Path shortening").
  bool all_candidates = false;
  // Terrain hold: a segment that replaces the input's points i..j touches no cell whose slope
  // magnitude Sl exceeds the largest Sl of the cells the input's segments i..j-1 touch, nor a
  // cell of a softer material (paved/unknown < gravel < sand) than the softest they touch: the
  // shortened path never trades the slope and soil the streamline chose for length. On flat
  // single-material grids (MovingAI) it changes nothing.
  bool hold_terrain = true;
  // Clearance (m, from obstacle cell centres) the shortened path keeps where the input had it:
  // the rule's clearance in the need terms above becomes max(min_clearance_cells, this / cell
  // size). 0 = the rule's.
  double min_clearance_m = 0.0;
};

enum class ShortenStatus {
  kOk = 0,
  kTooFewPoints,  // fewer than 2 points: the input is returned as it is
  kNonFinite,     // a NaN or infinite coordinate
  kOffMap,        // a point outside the grid
  kBadArgument,   // empty / inconsistent grid, non-finite or negative clearance, bad params
};
const char* shorten_status_name(ShortenStatus s);

struct ShortenStats {
  ShortenStatus status = ShortenStatus::kOk;
  double need_min_cells = 0;       // smallest clearance an output segment was held to
  double clearance_in_cells = 0;   // exact min clearance of the input (capped)
  double clearance_out_cells = 0;  // exact min clearance of the output (>= clearance_in_cells)
  double length_in_m = 0;          // input polyline length
  double length_out_m = 0;         // output polyline length (<= length_in_m)
  int pulled_vertices = 0;         // corners after step 1
  int vertices = 0;                // corners after steps 2-3 (before resampling)
  int segment_checks = 0;          // segments tested
};

// Terrain hold of one segment (ShortenParams::hold_terrain): the largest slope magnitude (rise
// over run) and material rank (0 paved/unknown, 1 gravel, 2 sand) a segment may touch.
struct TerrainCap {
  double slope;
  int material;
};

class PathShortener {
 public:
  explicit PathShortener(size_t max_points = 0) { reserve(max_points); }
  // Work space for inputs of up to max_points points (call at init).
  void reserve(size_t max_points);
  // Shortens pts[0..n) into *out (cleared first). Returns the status (also in stats->status).
  ShortenStatus shorten(const PlanningGrid& grid, const std::array<double, 2>* pts, size_t n,
                        double min_clearance_cells, const ShortenParams& params,
                        std::vector<std::array<double, 2>>* out, ShortenStats* stats = nullptr);

 private:
  struct Vertex {
    std::array<double, 2> p;  // cell units
    double need;              // clearance the segment from this vertex to the next is held to
    bool frozen;              // that segment is an input segment kept as it was
    TerrainCap cap;           // terrain hold of that segment (ShortenParams::hold_terrain)
  };
  double measure_input(const PlanningGrid& g, const std::array<double, 2>* pts, size_t n,
                       double min_clear, bool hold_terrain, ShortenStats& st);
  void pull(const PlanningGrid& g, const std::array<double, 2>* pts, size_t n, double min_clear,
            double c_in, bool keep_c_in, ShortenStats& st);
  void refine(const PlanningGrid& g, size_t cap, const ShortenParams& prm, ShortenStats& st);
  void resample(const std::array<double, 2>& first, const std::array<double, 2>& last, size_t n,
                double res, const ShortenParams& prm,
                std::vector<std::array<double, 2>>* out) const;
  void subdivide(size_t cap);
  bool relax_pass(const PlanningGrid& g, ShortenStats& st);
  void chaikin_pass(const PlanningGrid& g, size_t cap, ShortenStats& st);
  std::vector<double> seg_clear_;    // per input segment: exact clearance, < 0 = not acceptable
  std::vector<TerrainCap> seg_cap_;  // per input segment: the terrain its cells have
  std::vector<Vertex> v_, w_;
};

// Exact smallest distance (cells) from the segment a-b (map metres) to an obstacle cell centre,
// capped at cap (<= kClearanceCapCells); *free (optional) = the segment touches no obstacle cell
// and stays on the map.
double segment_clearance_cells(const PlanningGrid& grid, const std::array<double, 2>& a_m,
                               const std::array<double, 2>& b_m, double cap = kClearanceCapCells,
                               bool* free = nullptr);
// Exact smallest clearance (cells, capped at kClearanceCapCells) along a polyline (map metres);
// a single point: its clearance; no points: kClearanceCapCells.
double polyline_min_clearance_cells(const PlanningGrid& grid,
                                    const std::vector<std::array<double, 2>>& pts);
double polyline_length_m(const std::vector<std::array<double, 2>>& pts);

// Convenience for tools and tests (allocates): the shortened copy of pts; on a non-OK status other
// than kTooFewPoints the input itself is returned (stats->status says why).
std::vector<std::array<double, 2>> shorten_path(const PlanningGrid& grid,
                                                const std::vector<std::array<double, 2>>& pts,
                                                double min_clearance_cells,
                                                ShortenStats* stats = nullptr,
                                                const ShortenParams& params = ShortenParams{});

}  // namespace polibot::planner
