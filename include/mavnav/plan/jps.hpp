// Jump Point Search: the optimal 26-connected grid search of `astar`, made fast by symmetry
// pruning.
//
// Same moves, costs, safety radius, statuses, budgets and endpoint handling as GridSearch (whose
// preparation and completion steps it reuses): a move to one of the 26 neighbours costs 1, √2 or
// √3 voxels and is allowed only when every voxel of its bounding box is traversable (the strict
// Moving AI 3D rule). Instead of expanding every voxel, the search jumps along straight and
// diagonal rays and puts on the open list only the voxels where an optimal path may have to turn
// ("jump points"), so path lengths equal A*'s exactly while far fewer nodes are expanded.
//
// Pruning rules (canonical order "higher-dimensional move first"; derivation in src/plan/jps.cpp):
// - natural successors of a voxel entered by move d are d's sub-moves: moves whose every non-zero
//   component equals d's on that axis (d itself, its face diagonals and its straight parts);
// - entered by a straight move from p, a perpendicular move q (and q + d) is forced when a voxel
//   of q's perpendicular bounding box beside p is not traversable;
// - entered by a face diagonal d from p, the moves that add ±1 on the third axis are forced when
//   one of the three voxels beside box(p, p + d), shifted by ±1 on that axis, is not traversable;
// - a body diagonal has no forced successors (every compatible move is one of its sub-moves).
// Equal-cost arrivals from different directions are all kept (a per-voxel direction mask), so
// the result does not depend on which of several optimal paths reached a voxel first.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "mavnav/plan/grid_search.hpp"

namespace mavnav::plan {

class JumpPointSearch : public Planner {
 public:
  // `field` must outlive the planner. Throws mavnav::Error(kResourceLimit) for grids with a side
  // of 2²⁷ voxels or more (the parent encoding's limit), kBadInput for a jump limit below 1.
  explicit JumpPointSearch(const map::DistanceField& field, int max_jump_steps = kDefaultMaxJump);
  // Rays stop after this many steps (an unforced jump point: optimality is unaffected). Unbounded
  // rays scan whole octants of open space per expansion, which in 3D costs more than the open-list
  // work it saves; 8 measured fastest on the Moving AI maps (bench/bench_plan.cpp).
  static constexpr int kDefaultMaxJump = 8;
  [[nodiscard]] std::string name() const override { return "jps"; }
  PlanResult plan(const PlanRequest& request) override;

 private:
  struct HeapEntry {
    double f;
    double g;
    std::int64_t node;
    std::uint32_t directions;  // arrival directions (bits 0..25; bit 26 = start) to expand
  };

  [[nodiscard]] std::uint32_t successors(std::int64_t node, std::uint32_t arrivals) const;
  [[nodiscard]] std::int64_t jump(std::int64_t from, int move) const;
  [[nodiscard]] std::int64_t jump_straight(std::int64_t from, int move) const;
  [[nodiscard]] std::int64_t jump_face(std::int64_t from, int move) const;
  [[nodiscard]] std::int64_t jump_body(std::int64_t from, int move) const;
  [[nodiscard]] bool face_forced_here(std::int64_t node, int move) const;
  [[nodiscard]] bool move_allowed(std::int64_t from, int move) const;

  GridSearch grid_search_;
  int max_jump_;
  std::int64_t padded_count_ = 0;
  std::int64_t stride_y_ = 0;
  std::int64_t stride_z_ = 0;

  // Per-move tables (move m = its (dx, dy, dz) ∈ {-1,0,1}³ \ 0, in GridSearch's order).
  std::array<map::Index3, 26> dir_{};
  std::array<std::int64_t, 26> offset_{};
  std::array<double, 26> cost_{};
  std::array<int, 26> level_{};                      // number of non-zero components
  std::array<std::uint32_t, 26> sub_moves_{};        // natural successors (includes the move)
  std::array<std::vector<std::int64_t>, 26> box_{};  // other voxels of the move's bounding box
  std::array<std::vector<int>, 26> sub_rays_{};      // proper sub-moves, straight ones first
  // Straight moves: the 8 perpendicular neighbours, and for each the mask (over those 8) of its
  // perpendicular bounding box.
  std::array<std::array<std::int64_t, 8>, 26> ring_{};
  std::array<std::array<std::uint8_t, 8>, 26> ring_box_{};
  std::array<std::array<std::uint32_t, 8>, 26> ring_forced_moves_{};
  // Face diagonals: per side (±1 on the zero axis) the side offset, the three voxels beside the
  // parent box and the moves forced when one of them is blocked.
  std::array<std::array<std::int64_t, 2>, 26> side_step_{};
  std::array<std::array<std::array<std::int64_t, 3>, 2>, 26> side_cells_{};
  std::array<std::array<std::uint32_t, 2>, 26> side_forced_moves_{};

  // Per-query context for the jump functions.
  const std::uint8_t* traversable_ = nullptr;
  std::int64_t goal_node_ = 0;

  // Search workspace, reused across queries (stamped, never cleared per query).
  ZeroedBuffer<double> g_;
  ZeroedBuffer<std::uint32_t> parent_;   // arrival move (5 bits) << 27 | steps along it
  ZeroedBuffer<std::uint32_t> arrived_;  // directions already scheduled at the best g
  ZeroedBuffer<std::uint32_t> stamp_;
  std::uint32_t query_ = 0;
  std::vector<HeapEntry> heap_;
  std::vector<std::int64_t> chain_;
};

}  // namespace mavnav::plan
