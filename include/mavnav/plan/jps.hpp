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
// Rays, the bulk of the work (a diagonal probes its sub-rays at every step), are answered from
// bitsets built once per radius: the traversable voxels in three layouts (one per axis fastest);
// per straight direction, the voxels with a forced neighbour when entered along it; and per
// straight direction and per face diagonal, the voxels whose ray (no goal, no limit) stops at a
// jump point rather than at a blocked move, solved backwards from the far end of the rays 56
// voxels at a time (and, per face diagonal, where its ray stops by its own rule). A probe is then
// one bit test (a walk only when the goal lies in the ray's row or plane), a face ray that does not
// stop is rejected without a step, and a straight ray that is followed scans 56 voxels per pair of
// loads for its end. Cost: 39 bits per voxel and radius.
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
  // How far each kind of ray runs before it stops at an unforced jump point (optimality is
  // unaffected). Straight and face-diagonal rays are answered from precomputed bits, so they run
  // to their end; a body diagonal's every step probes its six sub-rays, and longer body rays trade
  // fewer expansions for longer walks (limits measured in docs/plan.md).
  struct RayLimits {
    int body = 4;
    int face = kUnlimited;
    int straight = kUnlimited;
  };
  static constexpr int kUnlimited = 1 << 30;
  // `field` must outlive the planner. Throws mavnav::Error(kResourceLimit) for grids with a side
  // of 2²⁷ voxels or more (the parent encoding's limit) or 2³⁷ voxels in all (the open list's),
  // kBadInput for a limit below 1.
  explicit JumpPointSearch(const map::DistanceField& field) : JumpPointSearch(field, RayLimits{}) {}
  JumpPointSearch(const map::DistanceField& field, const RayLimits& limits);
  // Both diagonal kinds limited to max_diagonal_steps.
  JumpPointSearch(const map::DistanceField& field, int max_diagonal_steps,
                  int max_straight_steps = kUnlimited)
      : JumpPointSearch(field,
                        RayLimits{max_diagonal_steps, max_diagonal_steps, max_straight_steps}) {}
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
  // with axis a fastest; layout 0's positions are kBitBias + node), advanced together along a ray.
  struct Cursor {
    std::int64_t node;
    std::array<std::int64_t, 3> bit;
    map::Index3 voxel;  // padded coordinates
  };
  // The traversable voxels of one radius as bits, in three layouts (axis a fastest in bits[a]);
  // per straight direction s = 2·axis + (1 if negative), in its axis's layout, forced[s]: the
  // voxels with a forced neighbour when entered along s.
  struct BitRows {
    std::uint64_t generation = 0;  // of the Traversability they were packed from
    std::array<std::vector<std::uint64_t>, 3> bits;
    std::array<std::vector<std::uint64_t>, 6> forced;
    // Whether each ray from a voxel stops (no goal, no limit): for the straight direction slot
    // s, at a forced voxel before a blocked one; for face diagonal m, at a jump point; and
    // (probe index face_end_[m]) whether a face ray entering the voxel along m stops there by
    // its own rule, which a walk known to stop then tests alone. One bitset per ray (probe index
    // probe_[m]) in layout 0, stored interleaved: word k of the group of 64 voxels q is
    // probes[q·probe_count_ + k]. A diagonal step probes up to six rays at one voxel, and a far
    // jump point then misses the cache in a few lines, not six.
    std::vector<std::uint64_t> probes;
  };
  struct HeapEntry {
    double f;
    double g;
    std::uint64_t key;  // voxel << 27 | arrival directions to expand (bits 0..25; 26 = start)
  };

  [[nodiscard]] std::uint32_t successors(std::int64_t node, std::uint32_t arrivals) const;
  [[nodiscard]] Cursor cursor_at(std::int64_t node) const;
  // The rays: steps from `from` to where the ray stops, or −1 when it runs into a blocked move.
  [[nodiscard]] std::int64_t jump(const Cursor& from, int move) const;
  [[nodiscard]] std::int64_t jump_straight(const Cursor& from, int move) const;
  // Whether the straight ray along `move` stops (jump_straight(from, move) >= 0), without
  // locating where.
  [[nodiscard]] bool straight_stops(const Cursor& from, int move) const;
  [[nodiscard]] std::int64_t goal_steps_on_row(const Cursor& from, int move) const;
  [[nodiscard]] bool goal_in_plane(const Cursor& from, int move) const;
  [[nodiscard]] std::int64_t jump_face(const Cursor& from, int move) const;
  // Whether the face ray along `move` stops (jump_face(from, move) >= 0).
  [[nodiscard]] bool face_stops(const Cursor& from, int move) const;
  // Bit `index` of the probe words for the voxel at layout-0 position `pos`; probe(pos, move) is
  // the precomputed answer for the ray along `move` from there.
  [[nodiscard]] bool probe_bit(std::int64_t pos, int index) const {
    return (probes_[(pos >> 6) * probe_count_ + index] >> (pos & 63) & 1U) != 0;
  }
  [[nodiscard]] bool probe(std::int64_t pos, int move) const {
    return probe_bit(pos, probe_[move]);
  }
  [[nodiscard]] std::int64_t jump_body(const Cursor& from, int move) const;
  [[nodiscard]] bool face_forced_here(std::int64_t node, int move) const;
  [[nodiscard]] bool move_allowed(std::int64_t from, int move) const;
  // Makes the per-query context (bytes, bit rows, goal) point at the data of `radius_m`'s
  // traversability, building its bit rows on first use.
  void bind(const Traversability& traversability, std::int64_t goal_node);
  void build_ray_bits(BitRows& rows) const;

  GridSearch grid_search_;
  std::int64_t body_limit_;
  std::int64_t face_limit_;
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
  std::array<int, 26> slot_{};                   // straight moves: 2·axis + (1 if negative)
  std::array<std::int64_t, 3> padded_extent_{};  // voxels per row of each layout
  std::array<int, 26> zero_axis_{};              // face diagonals: the axis they do not move on
  std::array<int, 26> probe_{};                  // straight and face moves: their probe bitset
  std::array<int, 26> face_end_{};               // face moves: their stop-here probe bitset
  int probe_count_ = 0;                          // 6, or 30 with the face rays
  // The precomputed rays hold only for limits no row is too short for; shorter limits walk.
  bool exact_straight_ = false;
  bool exact_face_ = false;
  std::int64_t longest_row_ = 0;  // padded voxels along the longest axis
  std::int64_t bit_words_ = 0;
  std::map<const Traversability*, std::unique_ptr<BitRows>> bit_rows_;

  // Per-query context for the jump functions.
  const std::uint8_t* traversable_ = nullptr;
  std::array<const std::uint64_t*, 3> bits_{};
  std::array<const std::uint64_t*, 6> forced_{};
  const std::uint64_t* probes_ = nullptr;
  map::Index3 goal_voxel_ = map::Index3::Zero();  // padded coordinates
  std::int64_t goal_node_ = 0;
  std::array<std::int64_t, 3> goal_bit_{};

  // Search workspace, reused across queries (stamped, never cleared per query).
  // What a visit reads and writes, in one 16-byte record (one cache miss per far jump point);
  // no parent: the path is traced back from the g values and arrival bits.
  struct NodeState {
    double g;
    std::uint32_t stamp;    // the query that wrote it
    std::uint32_t arrived;  // directions already scheduled at the best g
  };
  ZeroedBuffer<NodeState> state_;
  std::uint32_t query_ = 0;
  std::vector<HeapEntry> heap_;
  static constexpr std::size_t kLaneSize = 8;
  std::vector<HeapEntry> lane_;  // entries ahead of the heap's top, first one last
  struct RayEnd {
    std::int64_t node;
    std::int64_t steps;
    int move;
  };
  std::array<RayEnd, 26> ray_ends_{};  // one expansion's successors
  std::vector<std::int64_t> chain_;
};

}  // namespace mavnav::plan
