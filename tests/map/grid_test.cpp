#include <gtest/gtest.h>

#include "mavnav/core/error.hpp"
#include "mavnav/map/voxel_grid.hpp"

namespace mavnav::map {
namespace {

TEST(VoxelGrid, CentreIsHalfAVoxelFromTheCubeCorner) {
  const VoxelGrid grid(Index3(4, 5, 6), 0.25, Eigen::Vector3d(-1.0, 2.0, 0.0));
  const Eigen::Vector3d c = grid.centre(Index3(0, 0, 0));
  EXPECT_DOUBLE_EQ(c.x(), -0.875);
  EXPECT_DOUBLE_EQ(c.y(), 2.125);
  EXPECT_DOUBLE_EQ(c.z(), 0.125);
  EXPECT_DOUBLE_EQ(grid.centre(Index3(3, 4, 5)).z(), 1.375);
  EXPECT_TRUE(grid.bounds_max().isApprox(Eigen::Vector3d(0.0, 3.25, 1.5)));
}

TEST(VoxelGrid, CubesAreHalfOpen) {
  const VoxelGrid grid(Index3(4, 4, 4), 0.5, Eigen::Vector3d::Zero());
  EXPECT_EQ(grid.index_of(Eigen::Vector3d(0.0, 0.0, 0.0)), Index3(0, 0, 0));
  EXPECT_EQ(grid.index_of(Eigen::Vector3d(0.5, 0.4999, 1.0)), Index3(1, 0, 2));
  EXPECT_EQ(grid.index_of(Eigen::Vector3d(-0.01, 0.0, 0.0)), Index3(-1, 0, 0));
  EXPECT_FALSE(grid.contains(grid.index_of(Eigen::Vector3d(2.0, 0.0, 0.0))));
  EXPECT_TRUE(grid.contains(grid.index_of(Eigen::Vector3d(1.999, 1.999, 1.999))));
}

TEST(VoxelGrid, IndexRoundTrips) {
  const VoxelGrid grid(Index3(7, 3, 5), 0.1, Eigen::Vector3d(3.0, -2.0, 1.0));
  for (int z = 0; z < 5; ++z) {
    for (int y = 0; y < 3; ++y) {
      for (int x = 0; x < 7; ++x) {
        const Index3 v(x, y, z);
        EXPECT_EQ(grid.index_from_linear(grid.linear_index(v)), v);
        EXPECT_EQ(grid.index_of(grid.centre(v)), v);
        // Points anywhere strictly inside the cube map back to it.
        EXPECT_EQ(grid.index_of(grid.centre(v) + Eigen::Vector3d(0.049, -0.049, 0.0)), v);
        EXPECT_TRUE(grid.to_centre_coordinates(grid.centre(v)).isApprox(v.cast<double>(), 1e-12) ||
                    v == Index3::Zero());
      }
    }
  }
  EXPECT_EQ(grid.linear_index(Index3(1, 0, 0)), 1);
  EXPECT_EQ(grid.linear_index(Index3(0, 1, 0)), 7);
  EXPECT_EQ(grid.linear_index(Index3(0, 0, 1)), 21);
}

TEST(VoxelGrid, UnknownPolicyDecidesWhetherUnknownBlocks) {
  EXPECT_TRUE(VoxelGrid::blocks(VoxelState::kUnknown, UnknownPolicy::kOccupied));
  EXPECT_FALSE(VoxelGrid::blocks(VoxelState::kUnknown, UnknownPolicy::kFree));
  EXPECT_TRUE(VoxelGrid::blocks(VoxelState::kOccupied, UnknownPolicy::kFree));
  EXPECT_FALSE(VoxelGrid::blocks(VoxelState::kFree, UnknownPolicy::kOccupied));
}

TEST(VoxelGrid, CropKeepsVoxelsTouchingTheBoxAndStaysAligned) {
  VoxelGrid grid(Index3(10, 10, 10), 1.0, Eigen::Vector3d::Zero(), VoxelState::kFree);
  grid.set_state(Index3(3, 4, 5), VoxelState::kOccupied);
  const VoxelGrid crop = grid.cropped(
      Eigen::AlignedBox3d(Eigen::Vector3d(2.5, 3.5, 4.2), Eigen::Vector3d(4.5, 4.9, 6.0)));
  EXPECT_EQ(crop.size(), Index3(3, 2, 3));
  EXPECT_TRUE(crop.origin().isApprox(Eigen::Vector3d(2.0, 3.0, 4.0)));
  EXPECT_EQ(crop.state(Index3(1, 1, 1)), VoxelState::kOccupied);
  EXPECT_EQ(crop.counts().occupied, 1);
  EXPECT_THROW((void)grid.cropped(
                   Eigen::AlignedBox3d(Eigen::Vector3d(20, 20, 20), Eigen::Vector3d(21, 21, 21))),
               Error);
}

TEST(VoxelGrid, RejectsNonsenseConstruction) {
  EXPECT_THROW(VoxelGrid(Index3(0, 1, 1), 1.0, Eigen::Vector3d::Zero()), Error);
  EXPECT_THROW(VoxelGrid(Index3(1, 1, 1), 0.0, Eigen::Vector3d::Zero()), Error);
  EXPECT_THROW(VoxelGrid(Index3(1, 1, 1), std::nan(""), Eigen::Vector3d::Zero()), Error);
  EXPECT_THROW(VoxelGrid(Index3(1, 1, 1), 1.0, Eigen::Vector3d(0, std::nan(""), 0)), Error);
}

}  // namespace
}  // namespace mavnav::map
