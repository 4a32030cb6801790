// The 26-neighbour moves of the voxel grid, shared by every grid planner (astar, jps, theta):
// direction, linear offset in a padded grid, cost in voxels (1, √2, √3), the other voxels of the
// move's bounding box that the strict no-corner-cutting rule requires traversable, and the 3D
// octile distance that is the matching admissible, consistent heuristic.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <utility>
#include <vector>

namespace mavnav::plan {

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

}  // namespace mavnav::plan
