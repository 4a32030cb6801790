// The harmonic safeguard's fields (pipeline::HarmonicGuidance): the coarsening keeps every
// blocked fine voxel blocked, and in a hand-made cup open away from the goal the field's direction
// leads out through the mouth (where the local field's ∇clearance and a pull toward the goal
// both point into the closed end), pushes away from a wall beside the vehicle and, in the open,
// toward the goal.
#include <gtest/gtest.h>

#include "mavnav/map/distance_field.hpp"
#include "mavnav/pipeline/harmonic_guidance.hpp"
#include "test_support.hpp"

namespace mavnav::pipeline {
namespace {

using map::Index3;

TEST(HarmonicGuidance, CoarseningKeepsEveryBlockedVoxel) {
  map::VoxelGrid grid(Index3(5, 4, 4), 0.25, Eigen::Vector3d(1, 2, 3), map::VoxelState::kFree);
  grid.set_state(Index3(1, 3, 0), map::VoxelState::kOccupied);
  grid.set_state(Index3(2, 0, 3), map::VoxelState::kUnknown);
  const map::VoxelGrid coarse = coarsen_blocking(grid, 2, map::UnknownPolicy::kOccupied);
  EXPECT_EQ(coarse.size(), Index3(3, 2, 2));
  EXPECT_DOUBLE_EQ(coarse.resolution(), 0.5);
  EXPECT_EQ(coarse.origin(), grid.origin());
  // By hand: the occupied voxel's block, the unknown one's, and x = 2 (fine x = 4, 5; 5 is
  // outside the map) blocked; the rest free.
  for (int z = 0; z < 2; ++z) {
    for (int y = 0; y < 2; ++y) {
      for (int x = 0; x < 3; ++x) {
        const Index3 v(x, y, z);
        const bool blocked = x == 2 || v == Index3(0, 1, 0) || v == Index3(1, 0, 1);
        EXPECT_EQ(coarse.state(v), blocked ? map::VoxelState::kOccupied : map::VoxelState::kFree)
            << v.transpose();
      }
    }
  }
  const map::VoxelGrid lenient = coarsen_blocking(grid, 2, map::UnknownPolicy::kFree);
  EXPECT_EQ(lenient.state(Index3(1, 0, 1)), map::VoxelState::kFree);
  EXPECT_EQ(coarsen_blocking(grid, 1, map::UnknownPolicy::kOccupied).size(), grid.size());
}

TEST(HarmonicGuidance, LeadsOutOfTheCupAwayFromWallsTowardTheGoal) {
  const map::VoxelGrid grid = test::cup_map();
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  sim::Mission mission;
  mission.start_position = {1.0, 3.0, 1.0};   // outside the mouth
  const Eigen::Vector3d goal(6.6, 3.0, 1.0);  // beyond the closed end
  mission.waypoints = {{goal, 10.0, 0.0}};
  HarmonicGuidanceOptions options;
  options.coarsening = 1;
  options.tolerance = 1e-6;
  const HarmonicGuidance guidance(mission, field, options);
  ASSERT_EQ(guidance.legs().size(), 1u);
  ASSERT_TRUE(guidance.legs()[0].solved) << guidance.legs()[0].reason;

  // Deep in the cup, on its axis: the only way to the goal is back out through the mouth (−x),
  // although the goal lies at +x and the nearest wall's ∇clearance points −x only at the end.
  for (const double x : {2.6, 3.4, 4.2}) {
    const auto d = guidance.direction(0, {x, 3.0, 1.0});
    ASSERT_TRUE(d.has_value()) << x;
    EXPECT_NEAR(d->norm(), 1.0, 1e-9);
    EXPECT_LT(d->x(), -0.9) << x;
  }
  // Beside the cup's lower side wall (its face at y = 2 m), 0.15 m from it: away from the wall
  // (+y), and out of the cup (−x).
  const auto beside = guidance.direction(0, {3.4, 2.15, 1.0});
  ASSERT_TRUE(beside.has_value());
  EXPECT_GT(beside->y(), 0.0);
  EXPECT_LT(beside->x(), 0.0);
  // In the open between the closed end and the goal: toward the goal.
  const Eigen::Vector3d open(5.6, 3.0, 1.0);
  const auto toward = guidance.direction(0, open);
  ASSERT_TRUE(toward.has_value());
  EXPECT_GT(toward->dot((goal - open).normalized()), 0.9);
  // No field for another waypoint, or outside the map.
  EXPECT_FALSE(guidance.direction(1, open).has_value());
  EXPECT_FALSE(guidance.direction(0, {-5.0, 3.0, 1.0}).has_value());
}

TEST(HarmonicGuidance, AnUnsolvableLegSaysWhy) {
  const map::VoxelGrid grid = test::cup_map();
  const map::DistanceField field(grid, map::UnknownPolicy::kOccupied);
  sim::Mission mission;
  mission.start_position = {1.0, 3.0, 1.0};
  mission.waypoints = {{Eigen::Vector3d(4.6, 3.0, 1.0), 10.0, 0.0}};  // inside the closed end
  HarmonicGuidanceOptions options;
  options.coarsening = 1;
  const HarmonicGuidance guidance(mission, field, options);
  ASSERT_EQ(guidance.legs().size(), 1u);
  EXPECT_FALSE(guidance.legs()[0].solved);
  EXPECT_FALSE(guidance.legs()[0].reason.empty());
  EXPECT_FALSE(guidance.direction(0, {3.0, 3.0, 1.0}).has_value());
  // A budget too small to converge: not solved either, and the reason names the budget.
  mission.waypoints = {{Eigen::Vector3d(6.6, 3.0, 1.0), 10.0, 0.0}};
  options.max_updates_per_leg = 1000;
  const HarmonicGuidance starved(mission, field, options);
  EXPECT_FALSE(starved.legs()[0].solved);
  EXPECT_NE(starved.legs()[0].reason.find("expansion budget"), std::string::npos)
      << starved.legs()[0].reason;
}

}  // namespace
}  // namespace mavnav::pipeline
