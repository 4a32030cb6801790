// Any-angle planning: Lazy Theta* in 3D (Nash, Koenig & Tovey 2010), the `theta` planner.
//
// Grid searches turn only in multiples of 45°, so their paths are up to ~13 % longer than the
// straight line even in empty space. Theta* keeps the grid as its search graph but lets a node's
// parent be any earlier node it can see, so paths bend only at obstacle corners. "Can see" is the
// swept-sphere test on the distance field, field.segment_clear(parent centre, node centre, r),
// never a 1-voxel ray march (which clips corners); the lazy variant checks it once per expansion
// instead of once per generated neighbour. Exact shortcuts in front of it, each answering only
// what segment_clear (the verifier's test) would: a sum test on the two centre clearances
// (E(a) + E(b) − |ab| ≥ 2r proves the whole segment by the 1-Lipschitz bound), an integer walk
// over the lattice cells the segment crosses (all corners traversable: clear), an integer walk
// over the voxel cubes it meets (a blocked one: blocked), and each node remembers the last parent
// whose sight line failed, so the same link proposed again after a fallback is not walked again.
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
#include <map>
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
  // Of the tests, those the sum test and the two walks could not settle, left to
  // DistanceField::segment_clear.
  [[nodiscard]] std::int64_t last_sight_walks() const { return sight_walks_; }

  // The verdict of the search's cheap line-of-sight tests on the segment between the centres of
  // voxels a ≠ b (traversable at radius_m), for tests: kClear only when
  // field.segment_clear(centre(a), centre(b), radius_m) is true, kBlocked only when it is false,
  // kUndecided when the search would call segment_clear itself.
  enum class SightVerdict { kClear, kBlocked, kUndecided };
  SightVerdict sight_verdict(const map::Index3& a, const map::Index3& b, double radius_m);

 private:
  // 16 bytes, as astar's. `order` = tie << 32 | node, tie being the complemented bits of g as a
  // float: equal f pops the deeper node first, then the lower index (a strict total order, so the
  // pop sequence depends on the entries alone). No g in the entry: a popped entry is stale when
  // its f exceeds the node's current g + h.
  struct HeapEntry {
    double f;
    std::uint64_t order;
  };
  struct PopsFirst {
    bool operator()(const HeapEntry& a, const HeapEntry& b) const {
      // Bitwise, not short-circuit: no data-dependent branch on the tie in the sift loops.
      return (a.f < b.f) | ((a.f == b.f) & (a.order < b.order));
    }
  };
  // A voxel's search state, split as in astar by how often it is read: a 4-byte word that every
  // neighbour test reads first (tag << 1 | verified; tags 2·query = seen, 2·query + 1 = closed),
  // and the 16-byte link, read only for voxels this query has seen.
  struct Link {
    double g;  // voxels
    std::uint32_t parent;
    // The last parent whose sight line to this node failed (kNoNode: none this query). After a
    // fallback, a later neighbour with that same parent proposes the same link again; the
    // repeated test is then answered from here.
    std::uint32_t blocked_parent;
  };
  static constexpr std::uint32_t kNoNode = 0xFFFFFFFFU;
  static constexpr std::uint32_t kMaxTag = 0x7FFFFFFFU;
  [[nodiscard]] Eigen::Vector3d centre(std::int64_t node) const;
  // For one radius and every voxel lo of the padded grid, bit S (S ⊆ {x = 1, y = 2, z = 4}) is
  // set when every voxel lo + e, e ∈ {0, 1}^S, is traversable: the corners of the lattice cell
  // (of width 0 on the axes outside S) whose lower corner is lo. Built on a radius's first query.
  const std::vector<std::uint8_t>& free_cells(const Traversability& traversability);
  // The swept-sphere test between two voxel centres (padded indices): the exact sum pre-test on
  // their centre clearances, then the cell walk (cells_clear), for a segment not proven clear
  // the voxel walk (sight_blocked), then DistanceField::segment_clear. Coordinates are padded
  // ones; `walks` counts the calls left to segment_clear (not made when `decide` is false).
  [[nodiscard]] bool line_of_sight(const std::uint8_t* traversable, const std::uint8_t* free_cells,
                                   std::int64_t from, const map::Index3& from_v,
                                   const map::Index3& to_v, double radius, std::int64_t& walks,
                                   bool decide = true) const;
  // True only when segment_clear(centre(from), centre(to), r) is true (proof in theta.cpp): every
  // lattice cell the segment passes through — all of them around a point where it crosses
  // several lattice planes at once — has all its corners traversable at r.
  [[nodiscard]] bool cells_clear(const std::uint8_t* free_cells, std::int64_t from,
                                 const map::Index3& from_v, const map::Index3& to_v) const;

  // True only when segment_clear(centre(from), centre(to), r) is false: the segment passes
  // through a blocked voxel cube, or so near a voxel centre that its clearance cannot reach r.
  [[nodiscard]] bool sight_blocked(const std::uint8_t* traversable, std::int64_t from,
                                   const map::Index3& from_v, const map::Index3& to_v,
                                   double radius) const;

  GridSearch grid_search_;
  ThetaHeuristic heuristic_;
  std::int64_t stride_y_ = 0;
  std::int64_t stride_z_ = 0;
  GridMoves moves_;
  std::map<double, std::vector<std::uint8_t>> free_cells_by_radius_;
  std::uint64_t free_cells_generation_ = 0;  // the field's generation they were built at

  // Search workspace, reused across queries (tagged, never cleared per query).
  ZeroedBuffer<std::uint32_t> state_;
  ZeroedBuffer<Link> links_;
  std::uint32_t query_ = 0;
  BucketedHeap<HeapEntry, PopsFirst> heap_;
  std::int64_t sight_checks_ = 0;
  std::int64_t sight_repeats_ = 0;
  std::int64_t sight_walks_ = 0;
};

}  // namespace mavnav::plan
