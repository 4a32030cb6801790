// The seed report's planner (Appendix B), reproduced as a baseline: `classic`.
//
// It exists to be beaten in benchmarks, side by side with `astar` and `theta` on the same queries,
// not to be used. What it does, as in the report's code:
// - steps of one voxel (0.25 m on the EuRoC maps) to the 26 neighbours;
// - a step costs sqrt(|dx| + |dy| + |dz|) with the offsets in metres (the code's g, which is not
//   the Euclidean step length), the heuristic is the Manhattan distance to the goal in metres;
// - a neighbour is a valid successor only when the 5×5×5 block around it (2-voxel margin) holds no
//   voxel with occupancy above 0.1192, and it was not visited before;
// - the open list is cleared before each node's successors are generated, so the search is a greedy
//   walk: it always moves to the successor with the lowest f = g + h (first in the code's x, y, z
//   loop order on ties) and stops as soon as a successor is the goal;
// - collinear nodes are removed, and a start→goal ray cast with no margin replaces the whole path
// by
//   the straight segment when it hits nothing.
// Its safety margin is fixed by the 5×5×5 block, not by the request's radius. A path that comes
// closer than the request's radius is therefore not ok: it is returned as no_path, with the reason
// naming the clearance it has, and with its waypoints, length and min_clearance_m kept so that a
// comparison can still look at it (ClassicOptions::accept_below_radius returns it as ok instead,
// for benchmarks that count the violations). Statuses, budgets and endpoint validation are
// GridSearch's.
//
// Deviations from the report, where its code is undefined, crashes or never ends:
// - Dead ends: the code pops the last node and re-generates its parent's successors, which picks
//   the same dead end again forever (the TODO "fix deadlock"). Here a dead end returns no_path.
// - Nodes sit at voxel centres and the goal is reached when a successor is the goal's voxel; the
//   code queried points on a lattice through the start (the report's corner bug, §3.2.2) and
//   compared doubles for equality with the goal.
// - "Occupancy above 0.1192" is read through the query's unknown-space policy: occupied voxels, and
//   under the occupied policy unknown voxels and everything outside the map (where the code
//   dereferenced a null octree node). Start and goal are validated like GridSearch does at radius
//   0 (not inside blocked space, inside the map); unreachable goals are answered without search.
// - The ray cast is the exact no-margin line test, field.segment_clear(start, goal, 0), rather than
//   OctoMap's castRay, which can step diagonally through the corner between two blocked voxels; and
//   it is done once between start and goal, as §3.2.5 describes, rather than by the code's
//   optimizePath(), which re-plans when the ray is clear. It runs after the search, as in the code,
//   so a failed search is not rescued by it.
// - Collinear removal is path::remove_collinear (the code's cleanPath never sets its `cur`).
#pragma once

#include <cstdint>
#include <vector>

#include "mavnav/plan/grid_search.hpp"

namespace mavnav::plan {

struct ClassicOptions {
  bool ray_cast = true;          // §3.2.5; off shows the raw staircase of Figure 2.1
  bool remove_collinear = true;  // §3.2.4
  int margin_voxels = 2;         // the 5×5×5 block; the report also tried 3 (7×7×7)
  // false: a path closer than the request's radius is no_path (every ok path keeps the radius);
  // true: it is ok and its min_clearance_m shows the violation (the comparison benchmarks).
  bool accept_below_radius = false;
};

class ClassicPlanner : public Planner {
 public:
  // `field` must outlive the planner. Throws mavnav::Error(kBadInput) for a negative margin.
  explicit ClassicPlanner(const map::DistanceField& field, ClassicOptions options = {});
  [[nodiscard]] std::string name() const override { return "classic"; }
  PlanResult plan(const PlanRequest& request) override;
  [[nodiscard]] const ClassicOptions& options() const { return options_; }

 private:
  // True when no voxel within `margin_voxels` (Chebyshev) of v blocks; cached per map.
  bool block_free(const map::Index3& v);

  GridSearch grid_search_;
  ClassicOptions options_;
  std::vector<std::uint8_t> block_state_;     // 0 = not computed, 1 = free, 2 = blocked
  std::uint64_t block_state_generation_ = 0;  // the field's generation block_state_ is valid for
  std::vector<std::uint32_t> visited_;        // stamp = query number
  std::uint32_t query_ = 0;
};

}  // namespace mavnav::plan
