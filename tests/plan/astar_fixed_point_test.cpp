// astar's fixed-point costs against independent references: the heuristic must equal the
// obstacle-free grid distance under the same integer move costs (a brute-force Dijkstra over a
// box of offsets), be exactly consistent over every move, and the rounded move costs must be the
// nearest integers to √2 and √3 units (closed form in long double).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "mavnav/plan/grid_search.hpp"

namespace mavnav::plan {
namespace {

using Costs = FixedPointCosts;

TEST(AstarFixedPoint, MoveCostsAreTheNearestUnits) {
  const long double unit = static_cast<long double>(Costs::kUnitsPerVoxel);
  EXPECT_EQ(Costs::kAxis, Costs::kUnitsPerVoxel);
  EXPECT_LE(std::fabs(static_cast<long double>(Costs::kFace) - std::sqrt(2.0L) * unit), 0.5L);
  EXPECT_LE(std::fabs(static_cast<long double>(Costs::kBody) - std::sqrt(3.0L) * unit), 0.5L);
  EXPECT_EQ(Costs::move(1), Costs::kAxis);
  EXPECT_EQ(Costs::move(2), Costs::kFace);
  EXPECT_EQ(Costs::move(3), Costs::kBody);
}

// Dijkstra from the origin over the free 26-connected grid [-R, R]^3 with the integer costs; the
// box is large enough that no shortest path to |offset| ≤ R/2 needs to leave it.
TEST(AstarFixedPoint, HeuristicIsTheFreeSpaceDistanceOfTheIntegerCosts) {
  constexpr int kR = 12;
  constexpr int kSide = 2 * kR + 1;
  const auto index = [](int x, int y, int z) {
    return ((z + kR) * kSide + (y + kR)) * kSide + x + kR;
  };
  std::vector<std::uint64_t> dist(kSide * kSide * kSide, std::numeric_limits<std::uint64_t>::max());
  using Item = std::pair<std::uint64_t, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[index(0, 0, 0)] = 0;
  open.push({0, index(0, 0, 0)});
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (d != dist[i]) continue;
    const int x = i % kSide - kR;
    const int y = (i / kSide) % kSide - kR;
    const int z = i / (kSide * kSide) - kR;
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int axes = std::abs(dx) + std::abs(dy) + std::abs(dz);
          if (axes == 0 || std::abs(x + dx) > kR || std::abs(y + dy) > kR || std::abs(z + dz) > kR)
            continue;
          const std::uint64_t step = axes == 1   ? Costs::kAxis
                                     : axes == 2 ? Costs::kFace
                                                 : Costs::kBody;
          const int j = index(x + dx, y + dy, z + dz);
          if (d + step < dist[j]) {
            dist[j] = d + step;
            open.push({dist[j], j});
          }
        }
      }
    }
  }
  for (int z = -kR / 2; z <= kR / 2; ++z) {
    for (int y = -kR / 2; y <= kR / 2; ++y) {
      for (int x = -kR / 2; x <= kR / 2; ++x) {
        ASSERT_EQ(Costs::heuristic(x, y, z), dist[index(x, y, z)]) << x << " " << y << " " << z;
      }
    }
  }
}

// h(v) ≤ c(move) + h(v − move) exactly, for every move and every offset in a box (offsets up to
// 40 voxels, and a few far ones where the products are large).
TEST(AstarFixedPoint, HeuristicIsExactlyConsistent) {
  const auto check = [](int x, int y, int z) {
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int axes = std::abs(dx) + std::abs(dy) + std::abs(dz);
          if (axes == 0) continue;
          ASSERT_LE(Costs::heuristic(x, y, z),
                    Costs::move(axes) + Costs::heuristic(x - dx, y - dy, z - dz))
              << x << " " << y << " " << z << " move " << dx << " " << dy << " " << dz;
        }
      }
    }
  };
  for (int z = -20; z <= 20; ++z) {
    for (int y = -20; y <= 20; ++y) {
      for (int x = -20; x <= 20; ++x) check(x, y, z);
    }
  }
  check(70000, 69999, 3);
  check(-65536, 65535, -65534);
  check(1 << 20, -(1 << 19), 17);
}

}  // namespace
}  // namespace mavnav::plan
