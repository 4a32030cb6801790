// Planners on a map that changes between queries: after DistanceField::update, no planner may
// answer from caches of the old map (traversability, components, jps's bit rows, theta's free
// cells, classic's blocks, harmonic's solutions). A wall with one doorway; the doorway is closed
// and another opened, then both are closed.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/plan/planner.hpp"

namespace mavnav::plan {
namespace {

using map::Index3;
using map::VoxelChange;
using map::VoxelState;

constexpr double kRes = 0.5;
constexpr int kWallX = 15;  // the wall's voxels span world x ∈ [7.5, 8)

// Changes setting the wall's voxels with y in [y0, y1] to `state`.
std::vector<VoxelChange> doorway(int y0, int y1, VoxelState state, int nz) {
  std::vector<VoxelChange> changes;
  for (int z = 0; z < nz; ++z) {
    for (int y = y0; y <= y1; ++y) changes.push_back({Index3(kWallX, y, z), state});
  }
  return changes;
}

// The y (world) where the path crosses the wall's mid-plane; NAN when it never does.
double crossing_y(const std::vector<Eigen::Vector3d>& waypoints) {
  const double x = (kWallX + 0.5) * kRes;
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    const Eigen::Vector3d& a = waypoints[i - 1];
    const Eigen::Vector3d& b = waypoints[i];
    if ((a.x() - x) * (b.x() - x) <= 0.0 && a.x() != b.x()) {
      return a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x());
    }
  }
  return NAN;
}

bool required(const std::string& name) {
  return name == "astar" || name == "jps" || name == "theta";
}

TEST(MapUpdate, NoPlannerUsesACacheOfTheOldMap) {
  for (const std::string& name : planner_names()) {
    SCOPED_TRACE(name);
    const Index3 n(30, 20, 7);
    map::VoxelGrid grid(n, kRes, Eigen::Vector3d::Zero(), VoxelState::kFree);
    for (int z = 0; z < n.z(); ++z) {
      for (int y = 0; y < n.y(); ++y) grid.set_state(Index3(kWallX, y, z), VoxelState::kOccupied);
    }
    map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
    field.update(grid, doorway(3, 8, VoxelState::kFree, n.z()));  // doorway y ∈ [1.5, 4.5) m
    const std::unique_ptr<Planner> planner = make_planner(name, field, {});
    ASSERT_NE(planner, nullptr);
    PlanRequest request;
    request.start = grid.centre(Index3(4, 10, 3));
    request.goal = grid.centre(Index3(25, 10, 3));
    request.radius_m = 0.2;
    request.budget.time_ms = required(name) ? 5000.0 : 500.0;
    const auto check_path = [&](const PlanResult& result, double y_lo, double y_hi) {
      for (std::size_t i = 1; i < result.waypoints.size(); ++i) {
        EXPECT_TRUE(
            field.segment_clear(result.waypoints[i - 1], result.waypoints[i], request.radius_m))
            << "segment " << i << " is not clear on the updated map";
      }
      const double y = crossing_y(result.waypoints);
      EXPECT_GE(y, y_lo);
      EXPECT_LE(y, y_hi);
    };

    const PlanResult first = planner->plan(request);
    if (required(name)) {
      ASSERT_EQ(first.status, PlanStatus::kOk) << first.reason;
    }
    if (first.status == PlanStatus::kOk) check_path(first, 1.5, 4.5);

    // Close the doorway, open one at y ∈ [6, 9) m.
    std::vector<VoxelChange> changes = doorway(3, 8, VoxelState::kOccupied, n.z());
    const std::vector<VoxelChange> open = doorway(12, 17, VoxelState::kFree, n.z());
    changes.insert(changes.end(), open.begin(), open.end());
    field.update(grid, changes);
    const PlanResult second = planner->plan(request);
    if (required(name)) {
      ASSERT_EQ(second.status, PlanStatus::kOk) << second.reason;
    }
    if (second.status == PlanStatus::kOk) check_path(second, 6.0, 9.0);

    // Close it too: the goal is unreachable.
    field.update(grid, doorway(12, 17, VoxelState::kOccupied, n.z()));
    const PlanResult third = planner->plan(request);
    EXPECT_NE(third.status, PlanStatus::kOk) << "a path through a closed doorway";
    if (required(name)) {
      EXPECT_EQ(third.status, PlanStatus::kNoPath) << third.reason;
    }
  }
}

}  // namespace
}  // namespace mavnav::plan
