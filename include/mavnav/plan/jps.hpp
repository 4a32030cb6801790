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
//
// Straight rays, the bulk of the work (diagonal rays probe them at every step), are word-wide scans
// of bit rows: per radius, the traversable voxels are kept as three bitsets, one with each axis
// fastest, so a ray along any axis reads 64 voxels of its row and of the eight neighbouring rows
// per load and finds its end (first blocked voxel, first forced neighbour) with bit operations.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "mavnav/plan/grid_search.hpp"

namespace mavnav::plan {

class JumpPointSearch : public Planner {
 public:
  // `field` must outlive the planner. Throws mavnav::Error(kResourceLimit) for grids with a side
  // of 2²⁷ voxels or more (the parent encoding's limit), kBadInput for a jump limit below 1.
  explicit JumpPointSearch(const map::DistanceField& field, int max_jump_steps = kDefaultMaxJump,
                           int max_straight_steps = kDefaultMaxStraight);
  // Diagonal rays stop after max_jump_steps steps, straight rays (also the sub-rays a diagonal
  // probes) after max_straight_steps (an unforced jump point: optimality is unaffected). A
  // diagonal ray probes its sub-rays at every step, so long ones scan whole octants of open space
  // per expansion, which in 3D costs more than the open-list work it saves; straight rays are bit
  // scans of 56 voxels per load, cheap enough to run to their end. Diagonal limits 1 … 16 measured
  // on Simple/Complex: 1–2 fastest (bench/bench_plan.cpp, MAVNAV_JPS_MAX_JUMP; docs/plan.md).
  static constexpr int kDefaultMaxJump = 2;
  static constexpr int kDefaultMaxStraight = 1 << 30;
  [[nodiscard]] std::string name() const override { return "jps"; }
  PlanResult plan(const PlanRequest& request) override;

  // One ray of the search, exposed so tests can compare it with a step-by-step reference: from
  // voxel `from` (traversable at `radius_m`) along `direction` (one of the 26 moves, components in
  // {-1, 0, 1}), with `goal` as the query's goal voxel. Returns the voxel where the ray stops
  // (goal, forced neighbour, a sub-ray that stops, or the jump limit), or nothing when it runs into
  // a move the strict rule forbids. Throws mavnav::Error(kBadInput) for a bad direction or a `from`
  // that is not a traversable voxel of the grid.
  std::optional<map::Index3> jump_from(double radius_m, const map::Index3& from,
                                       const map::Index3& direction, const map::Index3& goal);

 private:
  // A voxel's position in the padded byte array and in the three bit layouts (bit[a]: the layout
  // with axis a fastest), advanced together along a ray.
  struct Cursor {
    std::int64_t node;
    std::array<std::int64_t, 3> bit;
  };
  // The traversable voxels of one radius as bits, in three layouts (axis a fastest in bits[a]).
  struct BitRows {
    std::array<std::vector<std::uint64_t>, 3> bits;
  };
  struct HeapEntry {
    double f;
    double g;
    std::int64_t node;
    std::uint32_t directions;  // arrival directions (bits 0..25; bit 26 = start) to expand
  };

  [[nodiscard]] std::uint32_t successors(std::int64_t node, std::uint32_t arrivals) const;
  [[nodiscard]] Cursor cursor_at(std::int64_t node) const;
  [[nodiscard]] std::int64_t jump(const Cursor& from, int move) const;
  [[nodiscard]] std::int64_t jump_straight(const Cursor& from, int move) const;
  [[nodiscard]] std::int64_t jump_face(const Cursor& from, int move) const;
  [[nodiscard]] std::int64_t jump_body(const Cursor& from, int move) const;
  [[nodiscard]] bool face_forced_here(std::int64_t node, int move) const;
  [[nodiscard]] bool move_allowed(std::int64_t from, int move) const;
  // Makes the per-query context (bytes, bit rows, goal) point at the data of `radius_m`'s
  // traversability, building its bit rows on first use.
  void bind(const Traversability& traversability, std::int64_t goal_node);

  GridSearch grid_search_;
  int max_jump_;
  std::int64_t straight_limit_;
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

  // Bit layouts: position of padded voxel (x, y, z) in layout a is kBitBias + Σ_c c·stride[a][c];
  // per move, the position change in each layout; per straight move, the layout it scans, its sign
  // and the positions of its eight ring rows (same order as ring_).
  std::array<std::array<std::int64_t, 3>, 3> bit_stride_{};
  std::array<std::array<std::int64_t, 26>, 3> bit_offset_{};
  std::array<int, 26> axis_{};
  std::array<std::array<std::int64_t, 8>, 26> ring_bits_{};
  std::int64_t bit_words_ = 0;
  std::map<const Traversability*, std::unique_ptr<BitRows>> bit_rows_;

  // Per-query context for the jump functions.
  const std::uint8_t* traversable_ = nullptr;
  std::array<const std::uint64_t*, 3> bits_{};
  std::int64_t goal_node_ = 0;
  std::array<std::int64_t, 3> goal_bit_{};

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
