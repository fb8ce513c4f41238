#pragma once
// Local HAPF planner on a rolling grid (thesis §3.3.5, extended), library polibot_planner.
//
// The window (default 40 m x 40 m at the DTM's full resolution) follows the rover. Its terrain is a
// circular buffer addressed by world cell (row mod N, col mod N): moving the window only resets the
// rows/columns that enter it, nothing is reallocated or copied. Perceived terrain patches write
// heights into the buffer; cells never seen fall back to the global obstacle map. Each cycle:
//  1. obstacles from the slope rule (Eq. 3.47) on perceived heights; cells that are obstacles here
//     but free in the global map are "new obstacles" and get provisional sources (Eq. 3.77),
//  2. Laplace on the window: Dirichlet on the window border (values of the global field) and at the
//     goal when inside, Neumann at obstacles; warm-started from the previous cycle's field (kept in
//     the buffer per world cell) and limited to max_iterations PCG iterations (incremental),
//  3. when the rover is farther than deviation_m from the global path, a provisional sink
//     (Eq. 3.77, ν < 0) on the global path lookahead_m ahead pulls it back,
//  4. the local path is the streamline of -∇(φ + Σ φ_local) from the rover.
// All memory is allocated in the constructor: cycle() does no heap allocation.
#include <array>
#include <cstdint>
#include <vector>

#include "polibot/msgs/terrain_patch_view.hpp"
#include "polibot/planner/hapf.hpp"
#include "polibot/planner/laplace.hpp"
#include "polibot/planner/planning_grid.hpp"

namespace polibot::planner {

struct LocalPlannerParams {
  double window_m = 40.0;                  // side of the square window
  double resolution_m = 0.25;              // cell size (the DTM's full resolution)
  double alpha_rad = 20.0 * M_PI / 180.0;  // maximum safe slope (Eq. 3.47)
  int max_iterations = 4;                  // PCG iterations per cycle (warm-started)
  double tolerance = 1e-8;                 // relative residual target
  // Preconditioner of the local solve (LaplaceSettings::max_levels / smoothing_sweeps). The window
  // has a Dirichlet border and a warm start, so its error is local and symmetric Gauss-Seidel PCG
  // (1 level) removes it at a fraction of the multigrid setup cost paid whenever the window moves.
  int solver_levels = 1;
  int smoothing_sweeps = 1;
  double source_strength = 1.0;  // ν of sources = strength * |∇φ| at rover * d0 (Eq. 3.77)
  double source_d0_m = 1.5;      // d0 of sources
  double sink_strength = 2.0;    // |ν| of the sink, same scaling
  double sink_d0_m = 8.0;        // d0 of the sink
  double deviation_m = 1.0;      // distance to the global path that triggers a sink
  double lookahead_m = 5.0;      // sink placed this far along the global path
  double path_length_m = 10.0;   // local path traced each cycle
  int max_sources = 256;         // provisional sources kept (one per 1 m block of new obstacles)
};

// A perceived terrain patch (same layout as terrain_patch_t): row-major, row 0 at the lowest y.
// The perceived patch as the message contract defines it (polibot/msgs/terrain_patch_view.hpp).
using TerrainPatchView = msgs::TerrainPatchView;

struct LocalCycleResult {
  bool ok = false;     // a local path with >= 2 points was traced
  int iterations = 0;  // PCG iterations this cycle
  double relative_residual = 0;
  int new_obstacle_cells = 0;  // obstacles here that the global map does not have
  int n_sources = 0;
  bool sink_active = false;
  double sink_m[2] = {0, 0};
  double deviation_m = 0;  // distance from the rover to the global path
};

class LocalPlanner {
 public:
  LocalPlanner(const LocalPlannerParams& params, int max_path_points);
  // The global context: grid, solved planner (for φ) and path; must outlive the local planner's
  // use. Resets the buffer. Allocation allowed (not in the cycle).
  void set_global(const PlanningGrid* grid, const GlobalPlanner* planner,
                  const std::vector<std::array<double, 2>>* global_path, const double goal_m[2],
                  double phi_goal);
  // Optional mask over the global grid (rows*cols, 1 = obstacle whatever is perceived): cells the
  // global planner made obstacles for what they are, not for their shape (terrain feedback: felt
  // soft soil). nullptr (default): perceived cells follow the slope rule only. Must outlive use.
  void set_terrain_mask(const std::vector<uint8_t>* mask) { terrain_mask_ = mask; }
  // Moves the window so it is centred on (x, y) (done by cycle() too). No allocation.
  void place(double x_m, double y_m);
  // Writes a perceived patch into the buffer (cells inside the window only). No allocation.
  void ingest_patch(const TerrainPatchView& patch);
  // One planning cycle at rover pose (map frame). No allocation.
  LocalCycleResult cycle(double x_m, double y_m);
  // The last local path (map frame), rover first.
  const std::vector<std::array<double, 2>>& path() const { return path_; }
  // Provisional sources (new obstacles) of the last cycle, map frame.
  const std::vector<std::array<double, 2>>& sources() const { return sources_; }
  // Window origin (lower-left corner, map frame) and size in cells.
  double origin_x_m() const { return c0_ * p_.resolution_m; }
  double origin_y_m() const { return r0_ * p_.resolution_m; }
  int cells() const { return n_; }
  // Logical access for tests: obstacle flag and φ of window cell (r, c) of the last cycle.
  uint8_t obstacle(int r, int c) const { return grid_.obstacle[grid_.index(r, c)]; }
  double phi(int r, int c) const { return phi_[static_cast<size_t>(r) * n_ + c]; }
  // Buffer storage addresses (tests check they never change).
  const void* storage_id() const { return ring_height_.data(); }
  int64_t shifts() const { return shifts_; }

 private:
  size_t ring_index(int wr, int wc) const;
  void recenter(int wr0, int wc0);
  void reset_ring_cell(int wr, int wc);
  bool global_obstacle_at(double x_m, double y_m) const;
  double global_phi_at(double x_m, double y_m, bool* ok) const;
  void chamfer_clearance();
  // cycle() phases (see the header comment's steps).
  void index_window();
  void mark_obstacles(LocalCycleResult& out);
  bool perceived_obstacle(int r, int c, size_t li);
  void set_up_laplace();
  void solve_window(LocalCycleResult& out);
  double gradient_at(int r, int c) const;
  void place_sink(double x, double y, LocalCycleResult& out) const;
  void add_local(double sx, double sy, double nu, double d0);
  void superpose_local(const LocalCycleResult& out, double grad_ref);
  void trace_local_path(double x, double y, LocalCycleResult& out);

  LocalPlannerParams p_;
  int n_ = 0;
  int max_path_points_;
  double slope_limit_;   // tan(α), Eq. 3.47
  int r0_ = 0, c0_ = 0;  // world cell of the window's logical (0, 0)
  bool placed_ = false;
  int64_t shifts_ = 0;
  // Circular buffer per world cell.
  std::vector<float> ring_height_;
  std::vector<uint8_t> ring_seen_;
  std::vector<double> ring_phi_;
  std::vector<uint8_t> ring_phi_valid_;
  // Contiguous per-cycle work arrays (logical order).
  PlanningGrid grid_;
  std::vector<uint8_t> type_;
  std::vector<double> phi_, phi_total_;
  std::vector<std::array<double, 2>> sources_;
  std::vector<uint8_t> block_used_;
  // Per logical row / column of the window: ring offset and global-grid index (-1 = off the map).
  std::vector<int32_t> ring_row_, ring_col_, grow_, gcol_;
  std::vector<int32_t> ing_pc_, ing_rc_;  // ingest_patch scratch: patch column, ring column
  int blocks_ = 0;
  std::vector<std::array<double, 2>> path_, trace_;
  LaplaceSolver solver_;
  // Global context.
  const PlanningGrid* ggrid_ = nullptr;
  const GlobalPlanner* gplanner_ = nullptr;
  const std::vector<std::array<double, 2>>* gpath_ = nullptr;
  const std::vector<uint8_t>* terrain_mask_ = nullptr;
  double goal_[2] = {0, 0};
  double phi_goal_ = -1e3;
};

}  // namespace polibot::planner
