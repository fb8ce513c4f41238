#pragma once
// Global HAPF planner (thesis §3.3.2-3.3.3), library polibot_planner: Laplace field with Dirichlet
// start/goal and Neumann walls, streamlines from N initial headings, costs c1-c4 (Eqs. 3.58-3.61)
// normalized over the candidates, weighted total (Eq. 3.55), best path.
//
// Completeness (issue 20): before solving, the start and goal are checked (off map, inside an
// obstacle or within the clearance of one) and a flood fill from the start under the one
// traversability rule (traversability.hpp: 8-connected, no corner cutting, min_clearance_cells)
// decides reachability: an unreachable goal is NO_PATH at once (a few ms on 512², no solve).
// The field is solved on the start's component only, without its dead ends (backbone.hpp: regions
// hanging from one articulation cell have the exact constant φ of that cell and are filled in
// afterwards), with a work bound (solver.max_work_units). Whatever the solver reached, the plan
// ends in a path: first the streamlines, then steepest descent from the start cell, and if the
// field is too flat or inaccurate for both (long thin passages, budget exhausted) the shortest grid
// path over the backbone (A*, the same moves; complete). The fallback may allocate when the planner
// was reserved for fewer points than that path has. CandidatePath::method says which produced the
// path. SOLVER_FAILED only for broken input (grid larger than the planner, non-finite field).
//
// Vanishing gradient: the field is solved in double precision by the multigrid-PCG solver to a
// relative residual of 1e-10; streamlines use only the gradient direction (unit steps), and where
// the interpolated gradient is too small or a step would not decrease φ or would come closer than
// one cell to an obstacle centre, the step falls back to discrete steepest descent between cell
// centres, which always progresses because every free cell's potential is a positive-weight
// average of its neighbours (discrete maximum principle).
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "polibot/planner/backbone.hpp"
#include "polibot/planner/laplace.hpp"
#include "polibot/planner/path_shortening.hpp"
#include "polibot/planner/planning_grid.hpp"
#include "polibot/planner/sinkage_model.hpp"
#include "polibot/planner/traversability.hpp"

namespace polibot::planner {

struct HapfParams {
  int n_headings = 12;                                       // N initial headings
  double phi_start = 1e3;                                    // Eq. 3.51
  double phi_goal = -1e3;                                    // Eq. 3.52
  std::array<double, 4> weights = {0.25, 0.25, 0.25, 0.25};  // w1..w4 (Eqs. 3.55-3.57)
  double step_cells = 0.5;                                   // streamline step
  double start_offset_cells = 1.5;                           // first point along each heading
  // The traversability rule's clearance (traversability.hpp): streamline points and the cells of
  // the solve domain keep at least this from obstacle centres.
  double min_clearance_cells = 1.0;
  // Bounded start escape (m; 0 or not finite = off): when the start point's cell is an obstacle
  // or closer than min_clearance_cells to one (the rover drifted a cell into a slope-limit cell),
  // the plan is made from the traversable cell of the goal's component whose centre is nearest to
  // the start point, if that centre is within start_escape_m of it (ties: lowest row, then
  // column); every path then begins at the start point itself, followed by that cell centre.
  // GlobalPlan::escaped_m and detail say so. Beyond the radius: START_IN_OBSTACLE as without.
  // Library default off (the planner node's default is planner.yaml hapf.start_escape_m).
  double start_escape_m = 0.0;
  // Default work bound of the global solve: ~60 PCG iterations of the V(2,2)-cycle (~12 WU each);
  // open terrain converges in 10-45 iterations, harder fields go to the fallback tracer.
  LaplaceSettings solver = default_solver();
  // Post-processing of the best candidate (issue 13, path_shortening.hpp): GlobalPlan::shortened,
  // held to min_clearance_cells and to the candidate's own clearance.
  ShortenParams shorten;
  static LaplaceSettings default_solver() {
    LaplaceSettings s;
    s.max_work_units = 800;
    s.direct_max_cells = 300000;  // sparse Cholesky when the multigrid PCG would not make it
    return s;
  }
};

// How a candidate path was produced (issue 20).
enum class PathMethod {
  kStreamline = 0,    // -∇φ streamline from one of the N headings (thesis §3.3.3)
  kSteepestDescent,   // the same tracer from the start cell centre (no heading reached the goal)
  kBackboneGridPath,  // A* (octile) over the backbone under the traversability rule (fallback)
  kDirect,            // start and goal in the same cell
};
const char* path_method_name(PathMethod m);

enum class PlanStatus {
  kOk = 0,
  kNoPath,  // goal not reachable from start (different components)
  kStartOffMap,
  kGoalOffMap,
  kStartInObstacle,
  kGoalInObstacle,
  kSolverFailed,
};
const char* plan_status_name(PlanStatus s);

struct PathMetrics {
  double length_m = 0;         // L
  double min_clearance_m = 0;  // d, distance to the nearest obstacle cell centre
  double mean_slope = 0;       // sl, mean absolute slope (rise over run), length-weighted
  double mean_sinkage_m = 0;   // Za, length-weighted
};

struct CandidatePath {
  double heading_rad = 0;
  bool reached_goal = false;
  std::vector<std::array<double, 2>> points;  // map frame, m, start first
  PathMetrics metrics;
  std::array<double, 4> c = {0, 0, 0, 0};  // c1..c4 normalized (Eqs. 3.58-3.61)
  double total = 0;                        // C (Eq. 3.55)
  bool duplicate = false;                  // same as an earlier candidate (within a cell)
  PathMethod method = PathMethod::kStreamline;
  // With HapfParams::shorten.all_candidates: this candidate shortened (empty when not shortened or
  // the shortener returned a non-OK status), its metrics and the shortener's figures.
  std::vector<std::array<double, 2>> shortened;
  PathMetrics shortened_metrics;
  ShortenStats shorten_stats;
  // The metrics the choice is made on: the shortened path's when there is one.
  const PathMetrics& scored_metrics() const {
    return shortened.empty() ? metrics : shortened_metrics;
  }
  // The points to follow: the shortened path when there is one.
  const std::vector<std::array<double, 2>>& path() const {
    return shortened.empty() ? points : shortened;
  }
};

struct GlobalPlan {
  PlanStatus status = PlanStatus::kSolverFailed;
  std::string detail;
  std::vector<CandidatePath> candidates;
  int best = -1;  // index into candidates
  SolveStats solve;
  int component_cells = 0;  // traversable cells reachable from the start
  int backbone_cells = 0;   // of those, the solve domain (backbone.hpp: dead ends removed)
  // > 0: the start point was not traversable and the plan was made from the cell centre this far
  // away (HapfParams::start_escape_m); the candidates' metrics are those of the paths from that
  // centre, the points (and every shortened path) begin with the start point itself.
  double escaped_m = 0;
  const CandidatePath* best_path() const { return best >= 0 ? &candidates[best] : nullptr; }

  // The best candidate after path shortening (HapfParams::shorten; path_shortening.hpp), empty
  // when shortening is off, the plan failed, or the shortener returned a non-OK status.
  std::vector<std::array<double, 2>> shortened;
  PathMetrics shortened_metrics;  // of `shortened` (same rules as the candidates' metrics)
  ShortenStats shorten_stats;     // status, lengths, clearances in and out
  // The path to follow: `shortened` when there is one, else the best candidate's points (empty
  // without a best candidate).
  const std::vector<std::array<double, 2>>& path() const {
    static const std::vector<std::array<double, 2>> kNone;
    if (!shortened.empty()) return shortened;
    return best >= 0 ? candidates[best].points : kNone;
  }

  // Buffers of candidates not in use, kept for the next plan into this object.
  std::vector<CandidatePath> spare;
  // Capacity for max_candidates candidates of max_points points each and a 256-byte detail, so
  // that GlobalPlanner::plan(..., this) allocates nothing (call once, at init).
  void reserve(int max_candidates, size_t max_points);
  // Sets candidates.size() to n reusing spare buffers; the added candidates start empty.
  void set_candidate_count(size_t n);
};

// Metrics of a polyline on the grid (used for candidates and for re-costing a followed path).
PathMetrics path_metrics(const PlanningGrid& grid, const std::vector<std::array<double, 2>>& pts,
                         const SinkageModel& sinkage);
PathMetrics path_metrics(const PlanningGrid& grid, const std::array<double, 2>* pts, size_t n,
                         const SinkageModel& sinkage);
// Normalizes c1..c4 over the candidates that reached the goal and sets total and best; each
// candidate is scored on scored_metrics() (its shortened path's when it has one).
void score_candidates(std::vector<CandidatePath>& cands, const std::array<double, 4>& weights,
                      int* best);
// The same selection over bare metrics: m[0..n) are scored as ONE candidate set (c1..c4
// normalized with that set's ranges, Eqs. 3.58-3.61; weighted total C, Eq. 3.55), exactly as
// score_candidates scores the candidates that reached the goal. Returns the index of the lowest C
// (the first on ties), -1 when n <= 0; totals (optional, n entries) receives every C. Used to
// compare paths of two different plans (the planner node's avoid-or-cross decision) in the units
// the multi-path selection uses. No allocation.
int best_of_pooled(const PathMetrics* m, int n, const std::array<double, 4>& weights,
                   double* totals);

class GlobalPlanner {
 public:
  // Reserves every work buffer for grids up to max_rows x max_cols.
  GlobalPlanner(int max_rows, int max_cols);
  // Plans into *out, reusing its buffers: no heap allocation once reserve_plan(params, out) was
  // called (the Laplace solver's multigrid setup is kept while the obstacle cells do not change).
  // Errors are out->status / out->detail, never exceptions.
  void plan(const PlanningGrid& grid, const double start_m[2], const double goal_m[2],
            const HapfParams& params, const SinkageModel& sinkage, GlobalPlan* out);
  // Convenience for tools and tests (allocates the returned plan).
  GlobalPlan plan(const PlanningGrid& grid, const double start_m[2], const double goal_m[2],
                  const HapfParams& params, const SinkageModel& sinkage);
  // Sizes out and the streamline buffer for the largest grid and params.n_headings (+1 fallback).
  void reserve_plan(const HapfParams& params, GlobalPlan* out);
  // Longest streamline kept for a rows x cols grid (points).
  static int max_streamline_points(int rows, int cols, const HapfParams& params);
  // The last solved potential (rows*cols, row-major) and its size.
  const std::vector<double>& phi() const { return phi_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  // φ at a map point, bilinear over open cells (walls mirrored); false if off map / all blocked.
  bool sample_phi(const PlanningGrid& grid, double x_m, double y_m, double* phi) const;

 private:
  LaplaceSolver solver_;
  std::vector<double> phi_;
  std::vector<uint8_t> type_;
  std::vector<uint8_t> traversable_, component_, live_;
  BackboneFinder backbone_;
  std::vector<int32_t> label_stack_, parent_;
  std::vector<std::pair<double, int32_t>> heap_;
  std::vector<double> dist_;
  // A* (octile) over the backbone from the start cell to the goal cell; the path of cell centres
  // into *out. False only if the goal is not on the backbone.
  bool backbone_astar(const PlanningGrid& g, int sr, int sc, int gr, int gc,
                      std::vector<std::array<double, 2>>* out);
  std::vector<std::array<double, 2>> line_;  // one streamline
  PathShortener shortener_;
  void shorten_candidates(const PlanningGrid& g, const HapfParams& P, const SinkageModel& sinkage,
                          GlobalPlan& out);
  void shorten_best(const PlanningGrid& g, const HapfParams& P, const SinkageModel& sinkage,
                    GlobalPlan& out);
  // plan() phases, in order: check the cells, solve φ, trace the headings, the two fallbacks.
  struct PlanCells {
    int sr, sc, gr, gc;  // start and goal cells (row, col)
  };
  // May move the start cell (start escape, HapfParams::start_escape_m) and set out.escaped_m.
  PlanStatus check_cells(const PlanningGrid& g, const double start[2], PlanCells& e,
                         const HapfParams& P, GlobalPlan& out, char* buf, size_t len);
  // The start escape: the nearest traversable cell of the goal's component within the radius
  // into e.sr, e.sc (component_ = that component); false when there is none or it is off.
  bool escape_start(const PlanningGrid& g, const double start[2], const HapfParams& P, PlanCells& e,
                    GlobalPlan& out);
  void solve_potential(const PlanningGrid& g, const PlanCells& e, const HapfParams& P,
                       GlobalPlan& out);
  void trace_headings(const PlanningGrid& g, const double start[2], const double goal[2],
                      const PlanCells& e, const HapfParams& P, const SinkageModel& sinkage,
                      GlobalPlan& out);
  bool trace_steepest_descent(const PlanningGrid& g, const double start[2], const double goal[2],
                              const PlanCells& e, const HapfParams& P, const SinkageModel& sinkage,
                              GlobalPlan& out);
  void backbone_grid_path(const PlanningGrid& g, const double start[2], const double goal[2],
                          const PlanCells& e, const SinkageModel& sinkage, GlobalPlan& out);
  int max_rows_ = 0, max_cols_ = 0;
  int rows_ = 0, cols_ = 0;
};

// Streamline of -∇φ from (x0, y0) (map metres) until within goal_tol_m of goal or max_points.
// phi is rows*cols on grid. Returns true when the goal was reached. Appends to *out (which is
// cleared first); never allocates beyond out's capacity when out->capacity() >= max_points.
// allowed (rows*cols, optional): 1 = the tracer may enter the cell (the planner passes the start's
// component under the traversability rule); nullptr = every free cell.
bool trace_streamline(const PlanningGrid& grid, const double* phi, double x0, double y0,
                      const double goal_m[2], double goal_tol_m, double step_cells,
                      double min_clearance_cells, int max_points,
                      std::vector<std::array<double, 2>>* out, const uint8_t* allowed = nullptr);

}  // namespace polibot::planner
