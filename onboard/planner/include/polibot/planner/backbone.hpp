#pragma once
// The part of a component that can carry potential between the start and the goal (issue 20),
// library polibot_planner. With Neumann walls, a region joined to the rest only through one cell
// (an articulation cell of the coupling graph: a dead-end corridor, a pocket behind a 1-cell gap)
// holds no Dirichlet cell, so the harmonic field is exactly constant there, equal to φ of that
// cell. Such regions are removed before the solve; what is left is the union of the biconnected
// blocks on the start-goal path of the block-cut tree (the "backbone"). On percolation-like dense
// random maps and on mazes (a perfect maze is a tree: the backbone is the one corridor) this is
// most of the component, and exactly the cells whose slow modes defeat multigrid coarsening.
// Moves are those of the traversability rule (traversability.hpp) over the component mask.
// Iterative Tarjan DFS, O(cells), no recursion; memory sized at construction (21 bytes per cell),
// no allocation per call.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace polibot::planner {

class BackboneFinder {
 public:
  explicit BackboneFinder(size_t max_cells);
  // component: rows*cols, 1 = cell of the start's component (containing s and g, linear indices).
  // Writes live (rows*cols): 1 = on the backbone. Returns the number of live cells, or -1 when
  // rows*cols exceeds the constructor's size or s / g are not in the component.
  int find(const uint8_t* component, int rows, int cols, int32_t s, int32_t g, uint8_t* live);
  // After find(): sets every component cell that is not live to the value of its DFS parent,
  // i.e. the φ of the articulation cell its dead region hangs from (the exact harmonic value).
  void fill_dead(const uint8_t* live, double* phi) const;

 private:
  size_t max_cells_;
  int count_ = 0;  // cells visited by the last find()
  std::vector<int32_t> disc_, low_, parent_, order_, diff_;
  std::vector<uint8_t> next_;
  std::vector<int32_t> stack_;
};

}  // namespace polibot::planner
