// Any-angle planning: Lazy Theta* in 3D (Nash, Koenig & Tovey 2010), the `theta` planner.
//
// Grid searches turn only in multiples of 45°, so their paths are up to ~13 % longer than the
// straight line even in empty space. Theta* keeps the grid as its search graph but lets a node's
// parent be any earlier node it can see, so paths bend only at obstacle corners. "Can see" is the
// swept-sphere test on the distance field, field.segment_clear(parent centre, node centre, r),
// never a 1-voxel ray march (which clips corners); the lazy variant checks it once per expansion
// instead of once per generated neighbour. Two exact shortcuts in front of it: a sum test on the
// two centre clearances (E(a) + E(b) − |ab| ≥ 2r proves the whole segment by the 1-Lipschitz
// bound), and each node remembers the last parent whose sight line failed, so the same link
// proposed again after a fallback is not walked again.
//
// Same moves, safety radius, statuses, budgets and endpoint handling as GridSearch (whose
// prepare/budget/fail steps it reuses): when line of sight fails, the node falls back to its best
// expanded grid neighbour, and a grid move is allowed only when every voxel of its bounding box is
// traversable (the strict rule), so every segment of the result keeps clearance ≥ r.
//
// Two deviations from Nash et al. (a) When the fallback raises a node's cost above the key it was
// popped with, the node goes back on the open list instead of being expanded. With that, every
// expanded node's cost is at most its 26-connected grid distance (the usual A* argument; it needs
// only a heuristic consistent for grid moves), so `theta` paths are never longer than `astar`
// paths between the same voxels. (b) The default heuristic is the octile distance, not the
// Euclidean one: on the Moving AI maps it expands 4-15x fewer nodes for paths ~1 % longer (see
// docs/benchmarks.md); ThetaHeuristic::kEuclidean gives the textbook search. The exact start and
// goal are then joined to the chain, skipping the first/last voxel centre whenever that segment is
// clear too.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "mavnav/plan/grid_search.hpp"

namespace mavnav::plan {

// The search's cost-to-go estimate (voxels). Euclidean is the classic choice for any-angle
// search; octile (the grid distance in free space) expands far fewer nodes. Both are consistent
// for grid moves, which is all the "never longer than astar" guarantee needs.
enum class ThetaHeuristic { kEuclidean, kOctile };
const char* to_string(ThetaHeuristic h);

class LazyThetaStar : public Planner {
 public:
  // `field` must outlive the planner.
  explicit LazyThetaStar(const map::DistanceField& field,
                         ThetaHeuristic heuristic = ThetaHeuristic::kOctile);
  [[nodiscard]] std::string name() const override { return "theta"; }
  PlanResult plan(const PlanRequest& request) override;

  // Line-of-sight tests done by the last query, and those of them answered by the remembered
  // blocked parent instead of a test (for benchmarks).
  [[nodiscard]] std::int64_t last_sight_checks() const { return sight_checks_; }
  [[nodiscard]] std::int64_t last_sight_repeats() const { return sight_repeats_; }

 private:
  struct HeapEntry {
    double f;
    double g;
    std::int64_t node;
  };
  // Min f; among equal f the deeper node (larger g) first; then the lower index.
  struct PopsFirst {
    bool operator()(const HeapEntry& a, const HeapEntry& b) const {
      if (a.f != b.f) return a.f < b.f;
      if (a.g != b.g) return a.g > b.g;
      return a.node < b.node;
    }
  };
  // The search state of one voxel in one record (one cache line per neighbour visited).
  // Indices are 32-bit (GridSearch refuses grids of 2³² voxels or more).
  struct NodeRecord {
    double g;
    std::uint32_t parent;
    // The last parent whose sight line to this node failed (kNoNode: none this query). After a
    // fallback, a later neighbour with that same parent proposes the same link again; the
    // repeated test is then answered from here.
    std::uint32_t blocked_parent;
    std::uint32_t stamp;    // 2·query: seen; 2·query + 1: closed
    std::uint8_t verified;  // parent link already proven clear
  };
  static constexpr std::uint32_t kNoNode = 0xFFFFFFFFU;
  [[nodiscard]] Eigen::Vector3d centre(std::int64_t node) const;
  // The swept-sphere test between two voxel centres (padded indices), with a cheap sufficient
  // pre-test on their centre clearances first.
  [[nodiscard]] bool line_of_sight(std::int64_t from, std::int64_t to, double radius) const;

  GridSearch grid_search_;
  ThetaHeuristic heuristic_;
  std::int64_t stride_y_ = 0;
  std::int64_t stride_z_ = 0;
  GridMoves moves_;

  // Search workspace, reused across queries (stamped, never cleared per query).
  ZeroedBuffer<NodeRecord> nodes_;
  std::uint32_t query_ = 0;
  // A strict total order, so the bucketed heap pops exactly what a plain heap would.
  BucketedHeap<HeapEntry, PopsFirst> heap_;
  std::int64_t sight_checks_ = 0;
  std::int64_t sight_repeats_ = 0;
};

}  // namespace mavnav::plan
