// GridSearch::traversability against its definition, voxel by voxel: traversable ⇔ centre
// clearance > 0 and ≥ r (the reference predicate of reference.hpp, evaluated in double), at radii
// that hit the clearances exactly and one double step either side of them (the float threshold
// must not move the boundary); components must be the 6-connected components found by a flood
// fill (labels constant across every face-adjacent pair, as many labels as flood components).
// Grid widths that are not multiples of 8 and long free rows exercise the 8-voxel run scan.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <vector>

#include "mavnav/plan/grid_search.hpp"
#include "reference.hpp"
#include "test_support.hpp"

namespace mavnav::plan {
namespace {

using map::Index3;

int flood_components(const map::DistanceField& field, double r) {
  const Index3 n = field.grid().size();
  std::vector<char> seen(static_cast<std::size_t>(n.prod()), 0);
  const auto at = [&](const Index3& v) -> char& { return seen[field.grid().linear_index(v)]; };
  int count = 0;
  for (int z = 0; z < n.z(); ++z) {
    for (int y = 0; y < n.y(); ++y) {
      for (int x = 0; x < n.x(); ++x) {
        const Index3 v(x, y, z);
        if (at(v) || !test::traversable(field, r, v)) continue;
        ++count;
        std::vector<Index3> stack{v};
        at(v) = 1;
        while (!stack.empty()) {
          const Index3 u = stack.back();
          stack.pop_back();
          for (int axis = 0; axis < 3; ++axis) {
            for (const int step : {-1, 1}) {
              Index3 w = u;
              w[axis] += step;
              if (!test::traversable(field, r, w) || at(w)) continue;
              at(w) = 1;
              stack.push_back(w);
            }
          }
        }
      }
    }
  }
  return count;
}

void check_radius(GridSearch& planner, const map::DistanceField& field, double r) {
  const Traversability& t = planner.traversability(r);
  const Index3 n = field.grid().size();
  std::set<std::int32_t> labels;
  std::int64_t traversable_count = 0;
  for (int z = -1; z <= n.z(); ++z) {
    for (int y = -1; y <= n.y(); ++y) {
      for (int x = -1; x <= n.x(); ++x) {
        const Index3 v(x, y, z);
        const std::int64_t p = planner.padded_index(v);
        const bool expected = test::traversable(field, r, v);  // false in the padding
        ASSERT_EQ(t.traversable[p] != 0, expected) << "r " << r << " at " << v.transpose();
        ASSERT_EQ(t.component[p] != 0, expected) << "r " << r << " at " << v.transpose();
        if (!expected) continue;
        ++traversable_count;
        labels.insert(t.component[p]);
        for (int axis = 0; axis < 3; ++axis) {
          Index3 w = v;
          w[axis] += 1;
          if (test::traversable(field, r, w)) {
            ASSERT_EQ(t.component[p], t.component[planner.padded_index(w)]) << v.transpose();
          }
        }
      }
    }
  }
  EXPECT_EQ(static_cast<int>(labels.size()), flood_components(field, r)) << "r " << r;
  if (r == 0.0) {
    EXPECT_GT(traversable_count, 0);
  }
}

TEST(AstarTraversability, MatchesTheDefinitionAtExactAndNeighbouringRadii) {
  const Index3 sizes[] = {Index3(13, 11, 7), Index3(70, 3, 4), Index3(9, 17, 5), Index3(1, 1, 1)};
  std::uint64_t seed = 5;
  for (const Index3& size : sizes) {
    for (const double occupied : {0.05, 0.2}) {
      const map::VoxelGrid grid = test::random_grid(size, occupied, 0.05, ++seed, 0.3);
      const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
      GridSearch planner(field);
      std::set<double> radii{0.0, 1e300};
      for (std::int64_t i = 0; i < grid.size().prod(); i += 7) {
        const double e = field.centre_clearance(i);
        radii.insert(e);
        radii.insert(std::nextafter(e, 1e300));
        if (e > 0.0) radii.insert(std::nextafter(e, 0.0));
      }
      for (const double r : radii) check_radius(planner, field, r);
    }
  }
}

}  // namespace
}  // namespace mavnav::plan
