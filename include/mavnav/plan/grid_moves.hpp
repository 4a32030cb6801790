// The 26-neighbour moves of the voxel grid, shared by every grid planner (astar, jps, theta):
// direction, linear offset in a padded grid, cost in voxels (1, √2, √3), the other voxels of the
// move's bounding box that the strict no-corner-cutting rule requires traversable, and the 3D
// octile distance that is the matching admissible, consistent heuristic. legal_moves() evaluates
// the strict rule for all 26 moves of a voxel at once from its 3×3×3 neighbourhood, which is what
// the planners' inner loops use instead of testing each move's box voxel by voxel.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

namespace mavnav::plan {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kSqrt2 = 1.4142135623730951;
inline constexpr double kSqrt3 = 1.7320508075688772;

// 3D octile distance in voxels: the grid distance in free space.
inline double octile_distance(int dx, int dy, int dz) {
  int a = std::abs(dx);
  int b = std::abs(dy);
  int c = std::abs(dz);
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return kSqrt3 * a + kSqrt2 * (b - a) + (c - b);
}

struct GridMoves {
  std::array<Eigen::Vector3i, 26> dir{};
  std::array<std::int64_t, 26> offset{};
  std::array<double, 26> cost{};
  std::array<std::vector<std::int64_t>, 26> box{};  // other voxels of each move's bounding box

  GridMoves() = default;
  // Moves in the order dz, dy, dx = −1…1 (x fastest), for a grid with the given strides.
  GridMoves(std::int64_t stride_y, std::int64_t stride_z) {
    int m = 0;
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          dir[m] = Eigen::Vector3i(dx, dy, dz);
          offset[m] = dx + dy * stride_y + dz * stride_z;
          const int axes = std::abs(dx) + std::abs(dy) + std::abs(dz);
          cost[m] = axes == 1 ? 1.0 : (axes == 2 ? kSqrt2 : kSqrt3);
          for (int bz = std::min(0, dz); bz <= std::max(0, dz); ++bz) {
            for (int by = std::min(0, dy); by <= std::max(0, dy); ++by) {
              for (int bx = std::min(0, dx); bx <= std::max(0, dx); ++bx) {
                if ((bx == 0 && by == 0 && bz == 0) || (bx == dx && by == dy && bz == dz)) continue;
                box[m].push_back(bx + by * stride_y + bz * stride_z);
              }
            }
          }
          ++m;
        }
      }
    }
  }
};

// Bytes a traversability array needs past its last voxel for legal_moves()' 4-byte row loads.
inline constexpr std::size_t kLegalMovesTail = 4;

// The moves allowed from `node` under the strict rule, as a mask over the 26 moves in GridMoves'
// order (bit m = move m). `traversable` holds one 0/1 byte per voxel of a grid padded by at least
// one blocked layer, with kLegalMovesTail readable bytes after the last voxel; `node` must be
// traversable and not in the padding.
//
// Why it is correct: a move d is allowed when every voxel v + e with e_i ∈ {0, d_i} is
// traversable. That conjunction over the box factors per axis: first AND each neighbour with the
// one that has its x step removed, then the result with the one that has the y step removed, then
// z. Each step is a shift and mask on the 27-bit word of the neighbourhood (bit (dz+1)·9 +
// (dy+1)·3 + (dx+1)).
inline std::uint32_t legal_moves(const std::uint8_t* traversable, std::int64_t node,
                                 std::int64_t stride_y, std::int64_t stride_z) {
  std::uint32_t word = 0;
  int shift = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy, shift += 3) {
      std::uint32_t row = 0;
      std::memcpy(&row, traversable + node + dy * stride_y + dz * stride_z - 1, sizeof(row));
      // Bytes b0, b1, b2 ∈ {0, 1} (little-endian order) → bits b0 | b1 << 1 | b2 << 2.
      const std::uint32_t bits = (((row & 0x010101U) * 0x010204U) >> 16) & 7U;
      word |= bits << shift;
    }
  }
  constexpr std::uint32_t kLowX = 0b001001001'001001001'001001001U;  // dx = −1
  constexpr std::uint32_t kMidX = kLowX << 1;
  constexpr std::uint32_t kHighX = kLowX << 2;
  constexpr std::uint32_t kLowY = 0b000000111'000000111'000000111U;  // dy = −1
  constexpr std::uint32_t kMidY = kLowY << 3;
  constexpr std::uint32_t kHighY = kLowY << 6;
  constexpr std::uint32_t kLowZ = 0x1FFU;  // dz = −1
  constexpr std::uint32_t kMidZ = kLowZ << 9;
  constexpr std::uint32_t kHighZ = kLowZ << 18;
  std::uint32_t box = word;
  box = (box & kMidX) | (box & (box >> 1) & kLowX) | (box & (box << 1) & kHighX);
  box = (box & kMidY) | (box & (box >> 3) & kLowY) | (box & (box << 3) & kHighY);
  box = (box & kMidZ) | (box & (box >> 9) & kLowZ) | (box & (box << 9) & kHighZ);
  // Drop the centre (bit 13) to get GridMoves' numbering.
  return (box & 0x1FFFU) | ((box >> 14) << 13);
}

}  // namespace mavnav::plan
