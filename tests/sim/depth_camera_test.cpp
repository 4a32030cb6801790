// The depth camera against hand-worked ranges: a wall x ≥ 3 m seen from x = 1 m returns
// 2 m / cos(angle off the wall's normal) on every ray; the ground plane z = 0; noise and dropouts
// at their rates; the same seed, the same frame.
#include <gtest/gtest.h>

#include <cmath>

#include "mavnav/core/error.hpp"
#include "mavnav/sim/depth_camera.hpp"

namespace mavnav::sim {
namespace {

map::VoxelGrid wall_world() {
  map::VoxelGrid grid(map::Index3(40, 40, 40), 0.1, Eigen::Vector3d::Zero(),
                      map::VoxelState::kFree);
  for (int z = 0; z < 40; ++z) {
    for (int y = 0; y < 40; ++y) {
      for (int x = 30; x < 40; ++x)
        grid.set_state(map::Index3(x, y, z), map::VoxelState::kOccupied);
    }
  }
  return grid;
}

TEST(DepthCamera, CastRayHitsTheWallAndTheGround) {
  const map::VoxelGrid grid = wall_world();
  const Eigen::Vector3d o(1.0, 2.0, 2.0);
  EXPECT_NEAR(*cast_ray(grid, o, Eigen::Vector3d::UnitX(), 8.0), 2.0, 1e-12);
  const Eigen::Vector3d slanted = Eigen::Vector3d(1.0, 0.5, 0.0).normalized();
  EXPECT_NEAR(*cast_ray(grid, o, slanted, 8.0), 2.0 / slanted.x(), 1e-12);
  EXPECT_FALSE(cast_ray(grid, o, -Eigen::Vector3d::UnitX(), 0.5));  // nothing within 0.5 m
  // Backwards the grid ends at x = 0 (free beyond) and the ray stays level: no hit.
  EXPECT_FALSE(cast_ray(grid, o, -Eigen::Vector3d::UnitX(), 8.0));
  // The ground plane: 45° down from z = 2, no map in the way before it.
  const map::VoxelGrid none;
  const Eigen::Vector3d down = Eigen::Vector3d(1.0, 0.0, -1.0).normalized();
  EXPECT_NEAR(*cast_ray(none, o, down, 8.0), 2.0 * std::sqrt(2.0), 1e-12);
  // From outside the grid, entering it: the wall face is at x = 3.
  EXPECT_NEAR(*cast_ray(grid, Eigen::Vector3d(-2.0, 2.0, 2.0), Eigen::Vector3d::UnitX(), 8.0), 5.0,
              1e-12);
}

TEST(DepthCamera, NoiselessFrameMatchesHandWorkedRanges) {
  DepthCameraParams p;
  p.noise_per_m2 = 0.0;
  p.dropout_probability = 0.0;
  DepthCamera camera(p, 7);
  ASSERT_EQ(camera.directions().size(), 160u * 120u);
  const map::VoxelGrid grid = wall_world();
  RigidBodyState pose;
  pose.position = {1.0, 2.0, 2.0};
  const DepthScan scan = camera.capture(0.5, pose, pose, &grid);
  ASSERT_EQ(scan.ranges.size(), camera.directions().size());
  EXPECT_EQ(scan.columns, 160);
  EXPECT_EQ(scan.rows, 120);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const Eigen::Vector3d& d = camera.directions()[i];
    ASSERT_NEAR(scan.ranges[i], 2.0 / d.x(), 1e-5) << "ray " << i;
  }
  // The corner rays point 45° left/right and 30° up/down at most (pinhole tangents).
  const Eigen::Vector3d& top_left = camera.directions().front();
  EXPECT_GT(top_left.y(), 0.0);
  EXPECT_GT(top_left.z(), 0.0);
  EXPECT_LT(top_left.y() / top_left.x(), 1.0);
  EXPECT_LT(top_left.z() / top_left.x(), std::tan(0.5 * p.vertical_fov_rad));
  // Turned by 180° the camera sees nothing within 8 m (+inf), except rays reaching the ground.
  RigidBodyState back = pose;
  back.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
  const DepthScan behind = camera.capture(0.6, back, back, &grid);
  for (std::size_t i = 0; i < behind.ranges.size(); ++i) {
    const Eigen::Vector3d& d = camera.directions()[i];
    const double ground = d.z() < 0 ? 2.0 / -d.z() : INFINITY;
    if (ground <= 8.0) {
      ASSERT_NEAR(behind.ranges[i], ground, 1e-5);
    } else {
      ASSERT_TRUE(std::isinf(behind.ranges[i]));
    }
  }
}

TEST(DepthCamera, NoiseGrowsWithRangeSquaredAndDropoutsAtTheirRate) {
  DepthCameraParams p;
  p.noise_per_m2 = 0.01;  // σ = 0.04 m at 2 m
  p.dropout_probability = 0.1;
  DepthCamera camera(p, 3);
  const map::VoxelGrid grid = wall_world();
  RigidBodyState pose;
  pose.position = {1.0, 2.0, 2.0};
  const DepthScan scan = camera.capture(0.5, pose, pose, &grid);
  double sum = 0.0, sq = 0.0;
  int n = 0, dropped = 0;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    if (scan.ranges[i] == 0.0f) {
      ++dropped;
      continue;
    }
    const double truth = 2.0 / camera.directions()[i].x();
    const double z = (scan.ranges[i] - truth) / (p.noise_per_m2 * truth * truth);
    sum += z;
    sq += z * z;
    ++n;
  }
  const double fraction = static_cast<double>(dropped) / static_cast<double>(scan.ranges.size());
  EXPECT_NEAR(fraction, 0.1, 0.01);  // 19200 draws: 3σ ≈ 0.0065
  EXPECT_NEAR(sum / n, 0.0, 0.05);
  EXPECT_NEAR(std::sqrt(sq / n), 1.0, 0.05);
  DepthCamera again(p, 3);
  EXPECT_EQ(again.capture(0.5, pose, pose, &grid).ranges, scan.ranges);
  DepthCamera other(p, 4);
  EXPECT_NE(other.capture(0.5, pose, pose, &grid).ranges, scan.ranges);
}

TEST(DepthCamera, RejectsNonPhysicalParameters) {
  DepthCameraParams p;
  p.min_range_m = 9.0;
  EXPECT_THROW(DepthCamera(p, 1), Error);
  p = {};
  p.columns = 0;
  EXPECT_THROW(DepthCamera(p, 1), Error);
}

}  // namespace
}  // namespace mavnav::sim
