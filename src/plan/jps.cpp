// Jump Point Search on the 26-connected grid under the strict no-corner-cutting rule.
//
// Why the pruning is optimal. Write a path as its sequence of moves and call move e a sub-move of
// d when every non-zero component of e equals d's. Among the optimal paths from start to goal take
// P*, the one whose sequence of move levels (1 = straight, 2 = face diagonal, 3 = body diagonal)
// is lexicographically largest. (All optimal paths have the same number of moves of each level,
// since 1, √2 and √3 are linearly independent over the rationals, so the comparison is between
// sequences of equal length.) Look at any two consecutive moves a then b of P*, turning at voxel n
// with p = n − a, m = n + b:
// 1. a and b never have opposite signs on an axis: zeroing those axes in both gives a strictly
//    cheaper pair whose bounding boxes lie inside box(n, m) ∪ box(p, n).
// 2. If b is a sub-move of a, the turn is "natural": the ray along a spawns it.
// 3. a straight (say +x), b = (bx, q) with q ≠ 0 in the yz plane, bx ∈ {0, 1}: the single move
//    (1, q) (cheaper, for bx = 0) or the pair (1, q) then +x (same cost, higher level first, for
//    bx = 1) is legal unless a voxel p + q' with q' in q's bounding box is blocked — the rest of
//    its box lies in box(n, m). So P* turns there only if such a voxel is blocked: b is forced.
// 4. a a face diagonal (say (ax, ay, 0)), b with bz = t ≠ 0: the body diagonal (ax, ay, t) from p,
//    followed by (b − (0, 0, t)) if non-zero, is cheaper or equal with a higher level first, and
//    is legal unless one of p + t·z, p + ax·x + t·z, p + ay·y + t·z is blocked. So b is forced.
// 5. a a body diagonal: every compatible b is a sub-move, nothing is forced.
// Hence P* is a chain of canonical runs (each move a sub-move of the previous one) joined at
// voxels with a forced successor. The jump functions follow exactly those runs: a ray stops at the
// goal, at a voxel with a legal forced successor, or (diagonals) where a sub-ray stops; the voxel
// is pushed with its arrival direction and later expanded with that direction's sub-moves and
// forced moves. Every voxel of P* where a ray stops is therefore pushed with the g of P* and the
// arrival direction of P*; since several optimal paths may reach it from different directions,
// each voxel keeps a mask of all directions that reached it at its best g (within a rounding
// tolerance) and is expanded once per direction. A* over these states with the octile heuristic
// (consistent, because a jump's cost is the cost of its grid moves) then returns an optimal path.
//
// Straight rays as bit scans. Along +x from p, step s lands on p + s·x; the ray stops with nothing
// at the first s where that voxel is blocked, and otherwise at the first s that is the goal, the
// jump limit, or has a forced neighbour: for a ring row q (one of the eight rows beside the ray)
// with perpendicular box B(q), all of B(q) free at step s and some of it blocked at step s − 1.
// With one 8-byte load per row holding steps s0 … s0 + 56 (W, bit i ↔ step s0 + i), "free at s" is
// W >> 1 and "free at s − 1" is W for bits i ↔ s = s0 + i + 1 (56 steps per load), so the rule is
// a handful of ANDs, ORs and NOTs over nine words and the answer is the lowest set bit (blocked
// wins a tie, as in the step-by-step ray, which tests the voxel before its ring). Negative
// directions read the bits that end at p and take the highest bit instead. The padding layer is
// blocked, so a ray leaves its row only through a blocked voxel and a goal bit found by position
// difference is really on the row. The same rule, evaluated once per radius for every voxel, gives
// the forced[s] bitsets, and a scan then needs two loads per 56 steps (free bits, forced bits).
//
// Rays answered in advance. Without the goal and the limits, whether a ray from v stops at a jump
// point depends on v + d alone: stops(v) = move v → v + d legal and (v + d is where the ray stops
// by its own rule, or stops(v + d)) — for a straight ray, "its own rule" is forced(v + d); for a
// face diagonal, a forced side move at v + d or a straight sub-ray from v + d that stops. So each
// bitset is solved from the far end of the rays backwards (solve_along), and the face rays after
// the straight ones they use. The goal changes the answer only where it is on the ray's row
// (straight) or in the ray's plane (face diagonal: the goal itself, or a sub-ray reaching it);
// those rays are walked step by step, and so are rays whose limit a row could exceed.
#include "mavnav/plan/jps.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>

#include <tbb/parallel_for.h>

#include "bit_layouts.hpp"
#include "mavnav/core/error.hpp"

namespace mavnav::plan {
namespace {

constexpr std::uint32_t kStartBit = 1U << 26;
constexpr std::uint32_t kAllMoves = (1U << 26) - 1;
constexpr int kStepBits = 27;
// Costs are sums of 1, √2 and √3 added in different orders, so equal path costs can differ in the
// last bits; anything closer than this (in voxels) is the same cost.
constexpr double kTieVoxels = 1e-9;
// Bit positions start one word in, so the loads of a negative ray near voxel 0 stay in the array.
constexpr std::int64_t kBitBias = 64;
// One unaligned 8-byte load holds 57 bits from any bit position; each decides kChunk steps (the
// 57th bit is the "free at s − 1" partner of the last).
constexpr int kChunk = 56;
constexpr std::uint64_t kScanBits = (std::uint64_t{1} << kChunk) - 1;

// Bits `pos` … `pos` + 56 of the array as bits 0 … 56 (the higher bits are garbage).
inline std::uint64_t load_bits(const std::uint64_t* words, std::int64_t pos) {
  std::uint64_t w = 0;
  std::memcpy(&w, reinterpret_cast<const unsigned char*>(words) + (pos >> 3), sizeof(w));
  return w >> (pos & 7);
}

// Steps s where a forced neighbour appears: `now` = ring rows free at s, `before` = free at s − 1
// (both in ring order (u, v) = (−1,−1), (0,−1), (1,−1), (−1,0), (1,0), (−1,1), (0,1), (1,1)).
inline std::uint64_t forced_steps(const std::array<std::uint64_t, 8>& now,
                                  const std::array<std::uint64_t, 8>& before) {
  // Face rows: their box is the row itself.
  std::uint64_t forced =
      (now[1] & ~before[1]) | (now[3] & ~before[3]) | (now[4] & ~before[4]) | (now[6] & ~before[6]);
  // Edge rows: their box is the row and its two face neighbours.
  forced |= (now[0] & now[1] & now[3]) & ~(before[0] & before[1] & before[3]);
  forced |= (now[2] & now[1] & now[4]) & ~(before[2] & before[1] & before[4]);
  forced |= (now[5] & now[3] & now[6]) & ~(before[5] & before[3] & before[6]);
  forced |= (now[7] & now[4] & now[6]) & ~(before[7] & before[4] & before[6]);
  return forced;
}

// The entry's voxel and arrival directions in one word (directions use bits 0..26).
constexpr int kDirectionBits = 27;

bool heap_after(double fa, double ga, std::uint64_t ka, double fb, double gb, std::uint64_t kb) {
  // Min-heap on f; among equal f the deeper node first, then the lower index, then directions.
  // f and g are finite and ≥ 0, so their bit patterns order as unsigned integers: integer
  // compares, without the unordered-result branches of floating-point ones.
  const auto fa_bits = std::bit_cast<std::uint64_t>(fa);
  const auto fb_bits = std::bit_cast<std::uint64_t>(fb);
  if (fa_bits != fb_bits) return fa_bits > fb_bits;
  const auto ga_bits = std::bit_cast<std::uint64_t>(ga);
  const auto gb_bits = std::bit_cast<std::uint64_t>(gb);
  if (ga_bits != gb_bits) return ga_bits < gb_bits;
  return ka > kb;
}

}  // namespace

JumpPointSearch::JumpPointSearch(const map::DistanceField& field, const RayLimits& limits)
    : grid_search_(field),
      body_limit_(limits.body),
      face_limit_(limits.face),
      straight_limit_(limits.straight) {
  if (limits.body < 1 || limits.face < 1 || limits.straight < 1) {
    throw Error(ErrorKind::kBadInput, "jps: the ray limits must be at least 1 step, got " +
                                          std::to_string(limits.body) + " (body), " +
                                          std::to_string(limits.face) + " (face) and " +
                                          std::to_string(limits.straight) + " (straight)");
  }
  const map::Index3 n = field.grid().size();
  if (n.maxCoeff() + 2 >= (1 << kStepBits)) {
    throw Error(ErrorKind::kResourceLimit,
                "jps: grid side of " + std::to_string(n.maxCoeff()) + " voxels is too large");
  }
  const double voxels = double(n.x() + 2) * double(n.y() + 2) * double(n.z() + 2);
  if (voxels >= std::ldexp(1.0, 64 - kDirectionBits)) {
    throw Error(ErrorKind::kResourceLimit, "jps: a grid of 2^37 voxels or more is too large");
  }
  const std::int64_t origin = grid_search_.padded_index(map::Index3(0, 0, 0));
  stride_y_ = grid_search_.padded_index(map::Index3(0, 1, 0)) - origin;
  stride_z_ = grid_search_.padded_index(map::Index3(0, 0, 1)) - origin;
  padded_count_ = stride_z_ * (n.z() + 2);
  const std::int64_t stride[3] = {1, stride_y_, stride_z_};
  const std::int64_t padded[3] = {n.x() + 2, n.y() + 2, n.z() + 2};
  for (int a = 0; a < 3; ++a) {
    const int j = (a + 1) % 3;
    const int k = (a + 2) % 3;
    padded_extent_[a] = padded[a];
    bit_stride_[a][a] = 1;
    bit_stride_[a][j] = padded[a];
    bit_stride_[a][k] = padded[a] * padded[j];
  }
  // Every layout is a bijection onto [0, padded_count); two spare words for the 8-byte loads that
  // start near the end.
  bit_words_ = (kBitBias + padded_count_ + 63) / 64 + 2;
  const std::int64_t longest = std::max({padded[0], padded[1], padded[2]});
  longest_row_ = longest;
  lane_.reserve(kLaneSize);
  exact_straight_ = straight_limit_ >= longest;
  exact_face_ = exact_straight_ && face_limit_ >= longest;
  probe_count_ = exact_face_ ? 30 : 6;
  const auto offset_of = [&](const map::Index3& d) {
    return d.x() * stride[0] + d.y() * stride[1] + d.z() * stride[2];
  };
  const auto move_of = [](const map::Index3& d) {
    // GridSearch's order: dz outer, then dy, then dx; the zero vector skipped.
    const int raw = (d.z() + 1) * 9 + (d.y() + 1) * 3 + (d.x() + 1);
    return raw > 13 ? raw - 1 : raw;
  };
  int m = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        dir_[m] = map::Index3(dx, dy, dz);
        offset_[m] = offset_of(dir_[m]);
        level_[m] = std::abs(dx) + std::abs(dy) + std::abs(dz);
        cost_[m] = level_[m] == 1 ? 1.0 : (level_[m] == 2 ? kSqrt2 : kSqrt3);
        for (int a = 0; a < 3; ++a) {
          bit_offset_[a][m] =
              dx * bit_stride_[a][0] + dy * bit_stride_[a][1] + dz * bit_stride_[a][2];
        }
        ++m;
      }
    }
  }
  int face_count = 0;
  for (m = 0; m < 26; ++m) {
    const map::Index3 d = dir_[m];
    // Sub-moves and the bounding box: every e with e_i ∈ {0, d_i}.
    for (int bz = std::min(0, d.z()); bz <= std::max(0, d.z()); ++bz) {
      for (int by = std::min(0, d.y()); by <= std::max(0, d.y()); ++by) {
        for (int bx = std::min(0, d.x()); bx <= std::max(0, d.x()); ++bx) {
          const map::Index3 e(bx, by, bz);
          if (e == map::Index3::Zero()) continue;
          sub_moves_[m] |= 1U << move_of(e);
          if (e != d) box_[m].push_back(offset_of(e));
        }
      }
    }
    box_[m].push_back(offset_[m]);  // the target last: the box check is the move check
    for (int want = 1; want < level_[m]; ++want) {
      for (int e = 0; e < 26; ++e) {
        if (level_[e] == want && (sub_moves_[m] >> e & 1U)) sub_rays_[m].push_back(e);
      }
    }
    if (level_[m] == 1) {
      int axis = 0;
      while (d[axis] == 0) ++axis;
      const int j = (axis + 1) % 3;
      const int k = (axis + 2) % 3;
      axis_[m] = axis;
      slot_[m] = 2 * axis + (d[axis] < 0 ? 1 : 0);
      probe_[m] = slot_[m];
      int r = 0;
      for (int v = -1; v <= 1; ++v) {
        for (int u = -1; u <= 1; ++u) {
          if (u == 0 && v == 0) continue;
          ring_[m][r] = u * stride[j] + v * stride[k];
          ring_bits_[m][r] = u * bit_stride_[axis][j] + v * bit_stride_[axis][k];
          map::Index3 q = map::Index3::Zero();
          q[j] = u;
          q[k] = v;
          ring_forced_moves_[m][r] = (1U << move_of(q)) | (1U << move_of(q + d));
          ++r;
        }
      }
      // ring_box_: positions (u', v') with u' ∈ {0, u}, v' ∈ {0, v} (same layout for every axis).
      r = 0;
      for (int v = -1; v <= 1; ++v) {
        for (int u = -1; u <= 1; ++u) {
          if (u == 0 && v == 0) continue;
          std::uint8_t mask = 0;
          int r2 = 0;
          for (int v2 = -1; v2 <= 1; ++v2) {
            for (int u2 = -1; u2 <= 1; ++u2) {
              if (u2 == 0 && v2 == 0) continue;
              if ((u2 == 0 || u2 == u) && (v2 == 0 || v2 == v)) mask |= std::uint8_t(1U << r2);
              ++r2;
            }
          }
          ring_box_[m][r] = mask;
          ++r;
        }
      }
    } else if (level_[m] == 2) {
      int k = 0;
      while (d[k] != 0) ++k;
      zero_axis_[m] = k;
      probe_[m] = 6 + face_count;
      face_end_[m] = 18 + face_count;
      ++face_count;
      const int i = (k + 1) % 3;
      const int j = (k + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        const int t = side == 0 ? 1 : -1;
        side_step_[m][side] = t * stride[k];
        side_cells_[m][side] = {-offset_[m] + t * stride[k], -d[i] * stride[i] + t * stride[k],
                                -d[j] * stride[j] + t * stride[k]};
        for (int ei = std::min(0, d[i]); ei <= std::max(0, d[i]); ++ei) {
          for (int ej = std::min(0, d[j]); ej <= std::max(0, d[j]); ++ej) {
            map::Index3 e = map::Index3::Zero();
            e[i] = ei;
            e[j] = ej;
            e[k] = t;
            side_forced_moves_[m][side] |= 1U << move_of(e);
          }
        }
      }
    }
  }
}

bool JumpPointSearch::move_allowed(std::int64_t from, int move) const {
  for (const std::int64_t b : box_[move]) {
    if (!traversable_[from + b]) return false;
  }
  return true;
}

// Entered `node` by a face diagonal: is a move towards either side of the zero axis forced (a
// voxel beside the parent box blocked) and legal (at least the straight side step)?
bool JumpPointSearch::face_forced_here(std::int64_t node, int move) const {
  for (int side = 0; side < 2; ++side) {
    if (!traversable_[node + side_step_[move][side]]) continue;
    const auto& cells = side_cells_[move][side];
    if (!traversable_[node + cells[0]] || !traversable_[node + cells[1]] ||
        !traversable_[node + cells[2]]) {
      return true;
    }
  }
  return false;
}

namespace {

// The scan of one straight ray in one bit layout; returns the step count where the ray stops, or
// −1 when it runs into a blocked voxel. `stop_step` (≥ 1) is the goal's step or the jump limit.
// The forced voxels come from the precomputed bitset `forced` (one load per chunk) when it is
// given, otherwise from the eight ring rows beside the ray.
template <bool kPositive>
std::int64_t scan_ray(const std::uint64_t* bits, const std::uint64_t* forced, std::int64_t pos,
                      const std::array<std::int64_t, 8>& ring, std::int64_t stop_step) {
  std::array<std::uint64_t, 8> now{};
  std::array<std::uint64_t, 8> before{};
  // Bounded: every load either decides the ray or advances kChunk steps towards `stop_step` (or,
  // with `forced`, towards the blocked padding at the row's end).
  for (std::int64_t s0 = 0;; s0 += kChunk) {
    std::uint64_t free_here = 0;
    std::uint64_t stop = 0;
    if constexpr (kPositive) {
      // Bit i ↔ step s0 + i + 1.
      const std::int64_t base = pos + s0;
      free_here = load_bits(bits, base) >> 1;
      if ((free_here & 1U) == 0) return -1;  // the common case in clutter: blocked at once
      if (forced != nullptr) {
        stop = load_bits(forced, base + 1);
      } else {
        for (int r = 0; r < 8; ++r) {
          const std::uint64_t w = load_bits(bits, base + ring[r]);
          now[r] = w >> 1;
          before[r] = w;
        }
        stop = forced_steps(now, before);
      }
      const std::int64_t i = stop_step - s0 - 1;
      if (i < kChunk) stop |= std::uint64_t{1} << i;
    } else {
      // Bit i ↔ step s0 + kChunk − i.
      const std::int64_t base = pos - s0 - kChunk;
      free_here = load_bits(bits, base);
      if ((free_here >> (kChunk - 1) & 1U) == 0) return -1;
      if (forced != nullptr) {
        stop = load_bits(forced, base);
      } else {
        for (int r = 0; r < 8; ++r) {
          const std::uint64_t w = load_bits(bits, base + ring[r]);
          now[r] = w;
          before[r] = w >> 1;
        }
        stop = forced_steps(now, before);
      }
      const std::int64_t i = s0 + kChunk - stop_step;
      if (i >= 0) stop |= std::uint64_t{1} << i;
    }
    const std::uint64_t blocked = ~free_here & kScanBits;
    stop &= kScanBits;
    if ((blocked | stop) == 0) continue;
    // Index k of the first event, step s0 + 1 + k; blocked first on a tie.
    int first_blocked = 64;
    int first_stop = 64;
    if constexpr (kPositive) {
      if (blocked != 0) first_blocked = std::countr_zero(blocked);
      if (stop != 0) first_stop = std::countr_zero(stop);
    } else {
      // Highest set bit h ↔ step s0 + kChunk − h, h = 63 − clz.
      constexpr int kSkip = 64 - kChunk;
      if (blocked != 0) first_blocked = std::countl_zero(blocked) - kSkip;
      if (stop != 0) first_stop = std::countl_zero(stop) - kSkip;
    }
    if (first_blocked <= first_stop) return -1;
    return s0 + 1 + first_stop;
  }
}

// Occluded fills: every bit of `seed`, spread through the runs of `through` below it (towards
// bit 0) or above it (towards bit 63) — a Kogge–Stone prefix over the 64 bits.
inline std::uint64_t fill_down(std::uint64_t seed, std::uint64_t through) {
  for (int shift = 1; shift < 64; shift *= 2) {
    seed |= through & (seed >> shift);
    through &= through >> shift;
  }
  return seed;
}
inline std::uint64_t fill_up(std::uint64_t seed, std::uint64_t through) {
  for (int shift = 1; shift < 64; shift *= 2) {
    seed |= through & (seed << shift);
    through &= through << shift;
  }
  return seed;
}

}  // namespace

// Steps from `from` along straight `move` to the goal when the goal can be on that row, else 0.
// By position difference in the ray's layout: a goal more than a row away is on another row, and
// one less than a row away but on the next row lies past the blocked padding, so the ray's scan
// stops before reaching it either way.
std::int64_t JumpPointSearch::goal_steps_on_row(const Cursor& from, int move) const {
  const int a = axis_[move];
  const std::int64_t to_goal =
      dir_[move][a] > 0 ? goal_bit_[a] - from.bit[a] : from.bit[a] - goal_bit_[a];
  return to_goal >= 1 && to_goal < padded_extent_[a] ? to_goal : 0;
}

// Face rays: only a goal in the ray's plane can end one other than by the ray's own rule (as the
// ray's voxel, or on a sub-ray from one).
bool JumpPointSearch::goal_in_plane(const Cursor& from, int move) const {
  const int k = zero_axis_[move];
  return from.voxel[k] == goal_voxel_[k];
}

std::int64_t JumpPointSearch::jump_straight(const Cursor& from, int move) const {
  const int a = axis_[move];
  const std::int64_t to_goal = goal_steps_on_row(from, move);
  const std::uint64_t* forced = nullptr;  // the ring rule then, voxel by voxel
  if (exact_straight_) {
    // Without the goal on its row, the ray stops only if its precomputed bit says so.
    if (to_goal == 0 && !probe(from.bit[0], move)) return -1;
    forced = forced_[slot_[move]];
  }
  // Exact rays have a limit no row reaches, so only the goal or the row's end stops them early.
  const std::int64_t stop_step =
      to_goal >= 1 && to_goal < straight_limit_ ? to_goal : straight_limit_;
  const std::int64_t pos = from.bit[a];
  return dir_[move][a] > 0 ? scan_ray<true>(bits_[a], forced, pos, ring_bits_[move], stop_step)
                           : scan_ray<false>(bits_[a], forced, pos, ring_bits_[move], stop_step);
}

bool JumpPointSearch::straight_stops(const Cursor& from, int move) const {
  if (exact_straight_ && goal_steps_on_row(from, move) == 0) return probe(from.bit[0], move);
  return jump_straight(from, move) >= 0;
}

bool JumpPointSearch::face_stops(const Cursor& from, int move) const {
  if (exact_face_ && !goal_in_plane(from, move)) return probe(from.bit[0], move);
  return jump_face(from, move) >= 0;
}

std::int64_t JumpPointSearch::jump_face(const Cursor& from, int move) const {
  const bool answered = exact_face_ && !goal_in_plane(from, move);
  if (answered && !probe(from.bit[0], move)) return -1;
  const std::int64_t step = offset_[move];
  const std::int64_t side_a = box_[move][0];
  const std::int64_t side_b = box_[move][1];
  const int ray_a = sub_rays_[move][0];
  const int ray_b = sub_rays_[move][1];
  if (answered) {
    // The ray stops at a jump point before any blocked move: find the first voxel that stops it
    // (within a row's length; past it the bitsets would be inconsistent, and the checked walk
    // below answers instead of looping).
    std::int64_t pos = from.bit[0];
    for (std::int64_t steps = 1; steps <= longest_row_; ++steps) {
      pos += step;
      if (probe_bit(pos, face_end_[move])) return steps;
    }
  }
  Cursor here = from;
  for (std::int64_t steps = 1;; ++steps) {
    const std::int64_t previous = here.node;
    here.node += step;
    if (!traversable_[here.node] || !traversable_[previous + side_a] ||
        !traversable_[previous + side_b]) {
      return -1;
    }
    for (int a = 0; a < 3; ++a) here.bit[a] += bit_offset_[a][move];
    here.voxel += dir_[move];
    if (here.node == goal_node_ || steps >= face_limit_) return steps;
    if (face_forced_here(here.node, move)) return steps;
    if (straight_stops(here, ray_a) || straight_stops(here, ray_b)) return steps;
  }
}

std::int64_t JumpPointSearch::jump_body(const Cursor& from, int move) const {
  Cursor here = from;
  for (std::int64_t steps = 1;; ++steps) {
    if (!move_allowed(here.node, move)) return -1;
    here.node += offset_[move];
    for (int a = 0; a < 3; ++a) here.bit[a] += bit_offset_[a][move];
    here.voxel += dir_[move];
    if (here.node == goal_node_ || steps >= body_limit_) return steps;
    for (const int ray : sub_rays_[move]) {
      if (level_[ray] == 1 ? straight_stops(here, ray) : face_stops(here, ray)) return steps;
    }
  }
}

std::int64_t JumpPointSearch::jump(const Cursor& from, int move) const {
  switch (level_[move]) {
    case 1:
      return jump_straight(from, move);
    case 2:
      return jump_face(from, move);
    default:
      return jump_body(from, move);
  }
}

JumpPointSearch::Cursor JumpPointSearch::cursor_at(std::int64_t node) const {
  const map::Index3 v = grid_search_.unpadded(node) + map::Index3::Ones();
  Cursor c{node, {}, v};
  for (int a = 0; a < 3; ++a) {
    c.bit[a] = kBitBias + v.x() * bit_stride_[a][0] + v.y() * bit_stride_[a][1] +
               v.z() * bit_stride_[a][2];
  }
  return c;
}

void JumpPointSearch::bind(const Traversability& traversability, std::int64_t goal_node) {
  traversable_ = traversability.traversable.data();
  auto found = bit_rows_.find(&traversability);
  // A rebuilt Traversability (after a map update) may reuse a freed one's address.
  if (found != bit_rows_.end() && found->second->generation != traversability.generation) {
    bit_rows_.erase(found);
    found = bit_rows_.end();
  }
  if (found == bit_rows_.end()) {
    // Built completely before it is kept, so a failed build leaves nothing half-made behind.
    auto rows = std::make_unique<BitRows>();
    rows->generation = traversability.generation;
    try {
      const map::Index3 n = grid_search_.field().grid().size();
      detail::pack_bit_layouts(traversable_, n.x() + 2, n.y() + 2, n.z() + 2, kBitBias, rows->bits);
      if (exact_straight_) build_ray_bits(*rows);
    } catch (const std::bad_alloc&) {
      const std::int64_t bitsets = 3 + (exact_straight_ ? 6 + probe_count_ : 0);
      throw Error(ErrorKind::kResourceLimit, "jps: cannot allocate " +
                                                 std::to_string(bit_words_ * 8 * bitsets >> 20) +
                                                 " MB of ray bitsets for this grid");
    }
    found = bit_rows_.emplace(&traversability, std::move(rows)).first;
  }
  const std::unique_ptr<BitRows>& slot = found->second;
  for (int a = 0; a < 3; ++a) bits_[a] = slot->bits[a].data();
  for (int s = 0; s < 6 && exact_straight_; ++s) {
    forced_[s] = slot->forced[s].data();
  }
  probes_ = slot->probes.data();
  goal_node_ = goal_node;
  const Cursor goal = cursor_at(goal_node);
  goal_bit_ = goal.bit;
  goal_voxel_ = goal.voxel;
}

namespace {

// Writes the low kChunk bits of `chunk` at bit position `pos` of the zeroed array `words`.
inline void store_bits(std::vector<std::uint64_t>& words, std::int64_t pos, std::uint64_t chunk) {
  const auto w = static_cast<std::size_t>(pos >> 6);
  const int shift = static_cast<int>(pos & 63);
  words[w] |= chunk << shift;
  if (shift > 64 - kChunk) words[w + 1] |= chunk >> (64 - shift);
}

// out(p) = keep(p) and (seed(p + delta) or out(p + delta)) for every position p of [lo, hi):
// a ray rule whose answer at p is the answer one step further on, solved from the far end of the
// rays. `keep` and `seed` give the bits of 57 positions from a position, as load_bits does.
// Chunks are narrower than |delta|, so out(p + delta) is final when it is read.
template <typename Keep, typename Seed>
void solve_along(std::vector<std::uint64_t>& out, std::int64_t delta, std::int64_t lo,
                 std::int64_t hi, const Keep& keep, const Seed& seed) {
  const std::int64_t width = std::min<std::int64_t>(kChunk, delta < 0 ? -delta : delta);
  const std::uint64_t mask = (std::uint64_t{1} << width) - 1;
  const std::int64_t chunks = (hi - lo + width - 1) / width;
  for (std::int64_t c = 0; c < chunks; ++c) {
    const std::int64_t base = lo + (delta > 0 ? chunks - 1 - c : c) * width;
    const std::uint64_t k = keep(base) & mask;
    if (k == 0) continue;
    const std::uint64_t ahead = seed(base + delta) | load_bits(out.data(), base + delta);
    store_bits(out, base, k & ahead & mask);
  }
}

}  // namespace

void JumpPointSearch::build_ray_bits(BitRows& rows) const {
  const std::int64_t words = bit_words_;
  const auto empty = [&] { return std::vector<std::uint64_t>(static_cast<std::size_t>(words), 0); };
  // Layers 0 and the last of a layout, and rows 0 and the last of the others, are padding (never
  // forced, never stopping); leaving them out keeps every neighbour load inside the arrays.
  const auto interior = [&](int a) {
    const std::int64_t layer = bit_stride_[a][(a + 2) % 3];
    const std::int64_t row = padded_extent_[a];
    return std::pair{kBitBias + layer + row, kBitBias + padded_count_ - layer - row};
  };
  // The forced-neighbour rule of scan_ray, 56 positions at a time, in layout `a` with ring
  // offsets `ring` and one step back along the ray at `back`.
  const auto forced_at = [](const std::uint64_t* free_bits, std::int64_t pos,
                            const std::array<std::int64_t, 8>& ring, std::int64_t back) {
    std::array<std::uint64_t, 8> now{};
    std::array<std::uint64_t, 8> before{};
    for (int r = 0; r < 8; ++r) {
      now[r] = load_bits(free_bits, pos + ring[r]);
      before[r] = load_bits(free_bits, pos + back + ring[r]);
    }
    return load_bits(free_bits, pos) & forced_steps(now, before) & kScanBits;
  };
  std::array<std::vector<std::uint64_t>, 30> rays;  // by probe index
  const std::uint64_t* free0 = rows.bits[0].data();
  const auto free_at = [free0](std::int64_t pos) { return load_bits(free0, pos); };
  std::vector<int> straight_moves;
  std::vector<int> face_moves;
  for (int m = 0; m < 26; ++m) {
    if (level_[m] == 1) straight_moves.push_back(m);
    if (level_[m] == 2) face_moves.push_back(m);
  }
  // Every direction's bitsets are written by one task (the face rays after the straight ones they
  // read), so the result does not depend on the threads.
  tbb::parallel_for(std::size_t{0}, straight_moves.size(), [&](std::size_t task) {
    const int m = straight_moves[task];
    const int a = axis_[m];
    const int s = slot_[m];
    const std::int64_t sigma = dir_[m][a];
    const std::uint64_t* free_bits = rows.bits[a].data();
    std::vector<std::uint64_t>& forced = rows.forced[s];
    forced = empty();
    const auto [lo, hi] = interior(a);
    for (std::int64_t base = lo; base < hi; base += kChunk) {
      if ((load_bits(free_bits, base) & kScanBits) == 0) continue;
      const std::uint64_t f = forced_at(free_bits, base, ring_bits_[m], -sigma);
      if (f != 0) store_bits(forced, base, f);
    }
    // stops(v) = free(v + d) and (forced(v + d) or stops(v + d)), in layout 0.
    std::vector<std::uint64_t>& stops = rays[probe_[m]];
    stops = empty();
    if (a != 0) {
      const auto [lo0, hi0] = interior(0);
      const std::int64_t d = offset_[m];
      solve_along(
          stops, d, lo0, hi0, [&](std::int64_t pos) { return free_at(pos) & free_at(pos + d); },
          [&](std::int64_t pos) { return forced_at(free0, pos, ring_[m], -d); });
      return;
    }
    // Along x the ray is the row itself: with T(w) = forced(w) or (free(w) and T(w + sigma)),
    // stops(v) = T(v + sigma), one occluded fill per word, carried from word to word.
    std::uint64_t previous = 0;  // T of the word processed before (the neighbour along -sigma)
    for (std::int64_t i = 0; i < words; ++i) {
      const auto w = static_cast<std::size_t>(sigma > 0 ? words - 1 - i : i);
      const std::uint64_t through = free0[w] & ~forced[w];
      std::uint64_t t = 0;
      if (sigma > 0) {
        t = fill_down(forced[w] | (through & (previous << 63)), through);
        stops[w] = (t >> 1) | (previous << 63);
      } else {
        t = fill_up(forced[w] | (through & (previous >> 63)), through);
        stops[w] = (t << 1) | (previous >> 63);
      }
      previous = t;
    }
  });
  const auto interleave = [&] {
    const auto count = static_cast<std::size_t>(probe_count_);
    rows.probes.resize(static_cast<std::size_t>(words) * count);
    constexpr std::size_t kGroups = 4096;
    tbb::parallel_for(
        std::size_t{0}, static_cast<std::size_t>(words), kGroups, [&](std::size_t q0) {
          const std::size_t q1 = std::min(q0 + kGroups, static_cast<std::size_t>(words));
          for (std::size_t q = q0; q < q1; ++q) {
            for (std::size_t k = 0; k < count; ++k) rows.probes[q * count + k] = rays[k][q];
          }
        });
    for (std::size_t k = 0; k < count; ++k) std::vector<std::uint64_t>().swap(rays[k]);
  };
  if (!exact_face_) {
    interleave();
    return;
  }
  // Face rays, in layout 0: face_stops(v) = move allowed from v and, at w = v + d, a forced side
  // move, a stopping straight sub-ray, or face_stops(w).
  // Plain variables, not a structured binding: the lambda below captures them.
  const std::int64_t lo0 = interior(0).first;
  const std::int64_t hi0 = interior(0).second;
  tbb::parallel_for(std::size_t{0}, face_moves.size(), [&](std::size_t task) {
    const int m = face_moves[task];
    const std::int64_t d = offset_[m];
    const std::uint64_t* stops_a = rays[probe_[sub_rays_[m][0]]].data();
    const std::uint64_t* stops_b = rays[probe_[sub_rays_[m][1]]].data();
    const std::int64_t side_a = box_[m][0];
    const std::int64_t side_b = box_[m][1];
    const auto allowed = [&](std::int64_t pos) {
      return free_at(pos) & free_at(pos + d) & free_at(pos + side_a) & free_at(pos + side_b);
    };
    const auto stops_at = [&](std::int64_t pos) {
      std::uint64_t forced_side = 0;
      for (int side = 0; side < 2; ++side) {
        const auto& cells = side_cells_[m][side];
        forced_side |=
            free_at(pos + side_step_[m][side]) &
            ~(free_at(pos + cells[0]) & free_at(pos + cells[1]) & free_at(pos + cells[2]));
      }
      return forced_side | load_bits(stops_a, pos) | load_bits(stops_b, pos);
    };
    std::vector<std::uint64_t>& ends = rays[face_end_[m]];
    ends = empty();
    for (std::int64_t base = lo0; base < hi0; base += kChunk) {
      const std::uint64_t end = free_at(base) & stops_at(base) & kScanBits;
      if (end != 0) store_bits(ends, base, end);
    }
    rays[probe_[m]] = empty();
    solve_along(rays[probe_[m]], d, lo0, hi0, allowed,
                [&](std::int64_t pos) { return load_bits(ends.data(), pos); });
  });
  interleave();
}

std::optional<map::Index3> JumpPointSearch::jump_from(double radius_m, const map::Index3& from,
                                                      const map::Index3& direction,
                                                      const map::Index3& goal) {
  if (direction.cwiseAbs().maxCoeff() != 1) {
    throw Error(ErrorKind::kBadInput,
                "jps: a ray direction needs components in {-1, 0, 1}, "
                "not all zero");
  }
  const map::VoxelGrid& grid = grid_search_.field().grid();
  if (!std::isfinite(radius_m) || radius_m < 0.0) {
    throw Error(ErrorKind::kBadInput, "jps: the radius must be a finite number >= 0");
  }
  if (!grid.contains(from) || !grid.contains(goal)) {
    throw Error(ErrorKind::kBadInput, "jps: ray start or goal outside the grid");
  }
  const Traversability& t = grid_search_.traversability(radius_m);
  const std::int64_t node = grid_search_.padded_index(from);
  if (t.traversable[static_cast<std::size_t>(node)] == 0) {
    throw Error(ErrorKind::kBadInput, "jps: the ray starts in a voxel that is not traversable");
  }
  bind(t, grid_search_.padded_index(goal));
  int move = 0;
  while (dir_[move] != direction) ++move;
  const std::int64_t steps = jump(cursor_at(node), move);
  if (steps < 0) return std::nullopt;
  return grid_search_.unpadded(node + steps * offset_[move]);
}

std::uint32_t JumpPointSearch::successors(std::int64_t node, std::uint32_t arrivals) const {
  if ((arrivals & kStartBit) != 0) return kAllMoves;
  std::uint32_t moves = 0;
  for (std::uint32_t rest = arrivals; rest != 0; rest &= rest - 1) {
    const int a = std::countr_zero(rest);
    moves |= sub_moves_[a];
    const std::int64_t previous = node - offset_[a];
    if (level_[a] == 1) {
      unsigned blocked_before = 0;
      for (int r = 0; r < 8; ++r) {
        blocked_before |= (traversable_[previous + ring_[a][r]] ? 0U : 1U) << r;
      }
      if (blocked_before == 0) continue;
      for (int r = 0; r < 8; ++r) {
        if ((blocked_before & ring_box_[a][r]) != 0) moves |= ring_forced_moves_[a][r];
      }
    } else if (level_[a] == 2) {
      for (int side = 0; side < 2; ++side) {
        const auto& cells = side_cells_[a][side];
        if (!traversable_[node + cells[0]] || !traversable_[node + cells[1]] ||
            !traversable_[node + cells[2]]) {
          moves |= side_forced_moves_[a][side];
        }
      }
    }
  }
  return moves;
}

PlanResult JumpPointSearch::plan(const PlanRequest& request) {
  PlanResult result;
  const std::optional<GridSearch::PreparedQuery> prepared = grid_search_.prepare(request, result);
  if (!prepared) return result;
  const GridSearch::PreparedQuery& query = *prepared;
  bind(*query.traversability, query.goal_node);
  const std::int64_t start_node = query.start_node;

  if (state_.size() != static_cast<std::size_t>(padded_count_)) {
    // Zeroed (calloc) arrays: stamp 0 marks every voxel unseen, and pages no search reaches are
    // never touched (the old up-front fill cost ≈ 1 s of the first query on a 67 M-voxel map).
    state_.reset(static_cast<std::size_t>(padded_count_));
    query_ = 0;
  }
  if (++query_ == 0) {  // wrapped: clear once every 2³² queries
    state_.zero();
    query_ = 1;
  }
  const std::uint32_t seen = query_;
  const auto h = [&](const map::Index3& voxel) {
    return octile_distance(goal_voxel_.x() - voxel.x(), goal_voxel_.y() - voxel.y(),
                           goal_voxel_.z() - voxel.z());
  };
  const auto after = [](const HeapEntry& a, const HeapEntry& b) {
    return heap_after(a.f, a.g, a.key, b.f, b.g, b.key);
  };
  // Entries that come before the heap's top when pushed (typically a jump towards the goal, whose f
  // does not grow) wait in a short sorted lane instead of going through the heap and straight back
  // out; each pop takes the earlier of the lane's and the heap's first, so the order is exact.
  const auto push = [&](double g, double h_next, std::int64_t node, std::uint32_t directions) {
    const HeapEntry entry{g + h_next, g,
                          static_cast<std::uint64_t>(node) << kDirectionBits | directions};
    if (lane_.size() < kLaneSize && (heap_.empty() || after(heap_.front(), entry))) {
      // The lane is kept with its first entry last.
      auto at = lane_.end();
      while (at != lane_.begin() && after(entry, *(at - 1))) --at;
      lane_.insert(at, entry);
      return;
    }
    heap_.push_back(entry);
    std::push_heap(heap_.begin(), heap_.end(), after);
  };

  heap_.clear();
  lane_.clear();
  state_[start_node] = {0.0, seen, kStartBit};
  push(0.0, h(cursor_at(start_node).voxel), start_node, kStartBit);
  bool found = false;
  while (!heap_.empty() || !lane_.empty()) {
    HeapEntry entry{};
    if (!lane_.empty() && (heap_.empty() || after(heap_.front(), lane_.back()))) {
      entry = lane_.back();
      lane_.pop_back();
    } else {
      std::pop_heap(heap_.begin(), heap_.end(), after);
      entry = heap_.back();
      heap_.pop_back();
      if (!heap_.empty()) {
        // Likely the next voxel expanded: its record loads while this one is expanded.
        __builtin_prefetch(&state_[static_cast<std::int64_t>(heap_.front().key >> kDirectionBits)]);
      }
    }
    const struct {
      double g;
      std::int64_t node;
      std::uint32_t directions;
    } top{entry.g, static_cast<std::int64_t>(entry.key >> kDirectionBits),
          static_cast<std::uint32_t>(entry.key) & ((1U << kDirectionBits) - 1)};
    if (top.g > state_[top.node].g + kTieVoxels) continue;  // superseded by a cheaper arrival
    if (top.node == goal_node_) {
      found = true;
      break;
    }
    if (grid_search_.budget_exceeded(query, request, ++result.stats.expanded, result)) {
      return result;
    }
    const std::uint32_t moves = successors(top.node, top.directions);
    const Cursor here = cursor_at(top.node);
    // All rays first, their ends' state prefetched, then the updates: the ends are far apart in
    // the grid, and their cache misses overlap with the remaining rays instead of each stalling.
    int ends = 0;
    for (std::uint32_t rest = moves; rest != 0; rest &= rest - 1) {
      const int e = std::countr_zero(rest);
      const std::int64_t steps = jump(here, e);
      if (steps < 0) continue;
      const std::int64_t next = top.node + steps * offset_[e];
      __builtin_prefetch(&state_[next]);
      ray_ends_[static_cast<std::size_t>(ends++)] = {next, steps, e};
    }
    for (int i = 0; i < ends; ++i) {
      const auto [next, steps, e] = ray_ends_[static_cast<std::size_t>(i)];
      const double g = top.g + static_cast<double>(steps) * cost_[e];
      const std::uint32_t bit = 1U << e;
      NodeState& state = state_[next];
      if (state.stamp != seen || g < state.g - kTieVoxels) {
        state = {g, seen, bit};
        push(g, h(here.voxel + static_cast<int>(steps) * dir_[e]), next, bit);
      } else if (g <= state.g + kTieVoxels && (state.arrived & bit) == 0) {
        // Another optimal arrival direction: expand this voxel again for its successors.
        state.arrived |= bit;
        push(state.g, h(here.voxel + static_cast<int>(steps) * dir_[e]), next, bit);
      }
    }
  }
  if (!found) {
    grid_search_.fail(query, PlanStatus::kNoPath, "the search space was exhausted", result);
    return result;
  }
  // The path, from the goal back, without a parent array (whose random write per improved voxel
  // cost as much as the state's): a voxel's arrival bits say along which moves it was reached at
  // its g, and the ray that did so started at an expanded voxel on the line behind it whose g is
  // smaller by exactly the ray's cost. Any voxel of this query on that line with such a g (within
  // the tie tolerance) is as good a predecessor: its g is the cost of a path to it, and the moves
  // from it to here are part of the ray, so legal. g falls by at least 1 per hop, so the walk
  // ends at the start; the step bound is a safeguard.
  chain_.clear();
  std::int64_t node = goal_node_;
  std::int64_t walked = 0;
  const std::int64_t max_walk = 3 * longest_row_ * (result.stats.expanded + 2);
  while (node != start_node) {
    chain_.push_back(node);
    const NodeState& here = state_[node];
    const int e = std::countr_zero(here.arrived & kAllMoves);
    std::int64_t previous = -1;
    if (e < 26) {
      for (std::int64_t k = 1; walked < max_walk; ++k, ++walked) {
        const std::int64_t v = node - k * offset_[e];
        if (v < 0 || v >= padded_count_ || traversable_[v] == 0) break;
        const NodeState& behind = state_[v];
        if (behind.stamp == seen &&
            std::abs(behind.g + static_cast<double>(k) * cost_[e] - here.g) <= 2 * kTieVoxels) {
          previous = v;
          break;
        }
      }
    }
    if (previous < 0) {
      grid_search_.fail(query, PlanStatus::kNoPath, "jps: the path could not be traced back",
                        result);
      return result;
    }
    node = previous;
  }
  chain_.push_back(start_node);
  std::reverse(chain_.begin(), chain_.end());
  grid_search_.complete(request, query, chain_, result);
  return result;
}

}  // namespace mavnav::plan
